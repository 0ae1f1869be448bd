// Benchmark (not a test): WASM decode time of this checkout's dist/ against another build of the
// package (`--before DIR`, a dist/ folder assembled by tools/build-wasm.sh from another commit),
// on the segments of a folder (default examples/data/recorded). Both builds are loaded into one
// process and alternate round by round, each decoding (and freeing) every file once per round, as
// bytes (Uint8Array) and as strings; the figures are the median and the best over rounds (on
// a shared machine the best is the steadier of the two).
//
// Usage: node bench/input-copy.mjs --before DIR [SEGMENT_DIR] [--rounds N] [--fields LIST]
//   --fields loc,boneRot  decode only these fields in both builds (the before build must know the
//                         decode option `fields`, or it decodes everything)
import { readdirSync, readFileSync } from 'node:fs';
import { join, resolve, dirname } from 'node:path';
import { fileURLToPath, pathToFileURL } from 'node:url';
import { performance } from 'node:perf_hooks';

const root = resolve(dirname(fileURLToPath(import.meta.url)), '..');
const args = process.argv.slice(2);
const valueOf = (flag) => (args.includes(flag) ? args[args.indexOf(flag) + 1] : undefined);
const before = valueOf('--before');
if (!before) throw new Error('usage: node bench/input-copy.mjs --before DIST_DIR [SEGMENT_DIR] [--rounds N]');
const rounds = Math.max(1, Number(valueOf('--rounds') || 15));
const fields = valueOf('--fields');
const options = fields ? { fields: fields.split(',') } : undefined;
const positional = args.filter((arg, i) => !arg.startsWith('--') && !['--before', '--rounds', '--fields'].includes(args[i - 1]));
const dir = resolve(positional[0] || join(root, 'examples/data/recorded'));
const files = readdirSync(dir).filter((name) => /^seg-.*\.json$/.test(name)).sort();
if (!files.length) throw new Error(`no seg-*.json in ${dir} (run tools/make-examples.sh)`);
const bytes = files.map((name) => new Uint8Array(readFileSync(join(dir, name))));
const texts = bytes.map((b) => new TextDecoder().decode(b));
const total = bytes.reduce((n, b) => n + b.length, 0);

async function load(distDir) {
  const module = await import(pathToFileURL(join(resolve(distDir), 'node.js')).href);
  return module.createDecoder;
}

function pass(decoder, inputs) {
  const start = performance.now();
  for (const input of inputs) decoder.decode(input, options).free();
  return performance.now() - start;
}

const median = (values) => [...values].sort((a, b) => a - b)[values.length >> 1];
const builds = [['before', await load(before)], ['after', await load(join(root, 'dist'))]];
console.log(`${files.length} segments, ${(total / 1e6).toFixed(1)} MB of JSON, ${rounds} rounds (ms per pass)${fields ? `, fields ${fields}` : ''}`);
for (const simd of [true, false]) {
  const decoders = await Promise.all(builds.map(([, create]) => create({ simd })));
  for (const [kind, inputs] of [['bytes', bytes], ['string', texts]]) {
    const times = decoders.map(() => []);
    decoders.forEach((d) => pass(d, inputs));  // warm-up
    for (let r = 0; r < rounds; r++) decoders.forEach((d, i) => times[i].push(pass(d, inputs)));
    const [b, a] = times.map(median);
    const [bMin, aMin] = times.map((t) => Math.min(...t));
    console.log(`${decoders[0].variant.padEnd(6)} ${kind.padEnd(6)}  median: before ${b.toFixed(2).padStart(8)}  after ${a.toFixed(2).padStart(8)}  after/before ${(a / b).toFixed(3)}` +
      `   best: before ${bMin.toFixed(2).padStart(8)}  after ${aMin.toFixed(2).padStart(8)}  after/before ${(aMin / bMin).toFixed(3)}`);
  }
  decoders.forEach((d) => d.destroy());
}
