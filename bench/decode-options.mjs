// Benchmark (not a test): what decoding only `loc` saves against a full decode in WASM (Node), on
// the segments of a folder (default examples/data/recorded, made by tools/make-examples.sh), for
// each module variant. Both selections run in one process with one decoder, alternating round by
// round; the figure is the median over rounds of the time to decode (and free) every file once.
//
// Usage: node bench/decode-options.mjs [DIR] [--rounds N]
import { readdirSync, readFileSync } from 'node:fs';
import { join, resolve, dirname } from 'node:path';
import { fileURLToPath } from 'node:url';
import { performance } from 'node:perf_hooks';
import { createDecoder, simdSupported } from 'rigstream';

const root = resolve(dirname(fileURLToPath(import.meta.url)), '..');
const args = process.argv.slice(2);
const roundsAt = args.indexOf('--rounds');
const rounds = roundsAt >= 0 ? Math.max(1, Number(args[roundsAt + 1])) : 15;
const dir = resolve(args.find((arg, i) => !arg.startsWith('--') && i !== roundsAt + 1) || join(root, 'examples/data/recorded'));
const files = readdirSync(dir).filter((name) => /^seg-.*\.json$/.test(name)).sort();
if (!files.length) throw new Error(`no seg-*.json in ${dir} (run tools/make-examples.sh)`);
const inputs = files.map((name) => new Uint8Array(readFileSync(join(dir, name))));
const bytes = inputs.reduce((n, input) => n + input.length, 0);

function decodeAll(decoder, options) {
  const start = performance.now();
  for (const input of inputs) decoder.decode(input, options).free();
  return performance.now() - start;
}

const median = (values) => [...values].sort((a, b) => a - b)[values.length >> 1];

console.log(`${inputs.length} segments, ${(bytes / 1e6).toFixed(1)} MB of JSON, ${rounds} rounds (median)`);
for (const simd of simdSupported() ? [true, false] : [false]) {
  const decoder = await createDecoder({ simd });
  const full = [], loc = [];
  decodeAll(decoder); decodeAll(decoder, { fields: ['loc'] });  // warm-up
  for (let r = 0; r < rounds; r++) {
    full.push(decodeAll(decoder));
    loc.push(decodeAll(decoder, { fields: ['loc'] }));
  }
  const f = median(full), l = median(loc);
  const rate = (ms) => `${(bytes / ms / 1e3).toFixed(1).padStart(7)} MB/s`;
  console.log(`${decoder.variant.padEnd(6)} full decode      ${f.toFixed(2).padStart(8)} ms  ${rate(f)}`);
  console.log(`${decoder.variant.padEnd(6)} fields: ['loc']  ${l.toFixed(2).padStart(8)} ms  ${rate(l)}`);
  console.log(`${decoder.variant.padEnd(6)} loc-only speed-up: ${(f / l).toFixed(2)}x`);
  decoder.destroy();
}
