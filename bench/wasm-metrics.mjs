// Benchmark (not a test): what the motion metrics cost next to decoding in WebAssembly, the WASM
// half of bench_metrics.cpp. A match of `rigstream simulate` (22 players + ball, 1 s segments) is
// written once into a folder (reused when it is there), then each pass reads every segment file,
// decodes it (timed) and feeds it to one MotionMetrics (timed: add(), and apart the figures() a
// live dashboard reads after each segment, and the JSON snapshot()). The best of --runs passes is
// kept for each.
//
// Usage: node bench/wasm-metrics.mjs [--minutes 90] [--runs 3] [--dir /tmp/rigstream-match-90]
//        [--cli build/rigstream] [--scalar]
import { execFileSync } from 'node:child_process';
import { existsSync, readdirSync, readFileSync, statSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join, resolve, dirname } from 'node:path';
import { fileURLToPath } from 'node:url';
import { performance } from 'node:perf_hooks';
import { createDecoder } from 'rigstream';

const root = resolve(dirname(fileURLToPath(import.meta.url)), '..');
const args = process.argv.slice(2);
const option = (name, fallback) => (args.includes(name) ? args[args.indexOf(name) + 1] : fallback);
const minutes = Number(option('--minutes', '90'));
const runs = Number(option('--runs', '3'));
const dir = resolve(option('--dir', join(tmpdir(), `rigstream-match-${minutes}`)));
const cli = resolve(option('--cli', join(root, 'build/rigstream')));
const simd = !args.includes('--scalar');

const segments = Math.round(minutes * 60);
const listed = () => (existsSync(dir) ? readdirSync(dir).filter((f) => /^seg-\d+\.json$/.test(f)).sort() : []);
if (listed().length !== segments) {
  console.log(`simulating ${minutes} min into ${dir} (once; reused by later runs)…`);
  execFileSync(cli, ['simulate', '--seed', '1', '--seconds', String(segments), '--segment', '1', '--out', dir], { stdio: 'inherit' });
}
const files = listed().map((f) => join(dir, f));
const bytes = files.reduce((sum, f) => sum + statSync(f).size, 0);

const decoder = await createDecoder({ simd });
let best = { decode: Infinity, add: Infinity, figures: Infinity, snapshot: Infinity, values: 0 };
for (let run = 0; run < runs; run++) {
  const metrics = decoder.createMetrics();
  let decode = 0, add = 0, figures = 0, snapshot = 0, values = 0;
  for (const file of files) {
    const input = readFileSync(file);   // reading is not timed
    let t = performance.now();
    const segment = decoder.decode(input);
    decode += performance.now() - t;
    values += countValues(segment);
    t = performance.now();
    metrics.add(segment);
    add += performance.now() - t;
    t = performance.now();
    metrics.figures();
    figures += performance.now() - t;
    t = performance.now();
    metrics.snapshot();
    snapshot += performance.now() - t;
    segment.free();
  }
  const frames = metrics.snapshot().frames;
  metrics.destroy();
  console.log(`run ${run + 1}: decode ${(decode / 1000).toFixed(3)} s, metrics add ${(add / 1000).toFixed(3)} s, figures ${(figures / 1000).toFixed(3)} s, snapshot ${(snapshot / 1000).toFixed(3)} s (${frames} frames)`);
  best = { decode: Math.min(best.decode, decode), add: Math.min(best.add, add), figures: Math.min(best.figures, figures), snapshot: Math.min(best.snapshot, snapshot), values };
}
console.log(`\n${decoder.variant} WASM, ${files.length} segments, ${(bytes / 2 ** 20).toFixed(0)} MiB of JSON, ${(best.values / 1e6).toFixed(0)} M values; best of ${runs}`);
console.log(`decode: ${(best.decode / 1000).toFixed(3)} s   metrics add: ${(best.add / 1000).toFixed(3)} s   figures() after each: ${(best.figures / 1000).toFixed(3)} s   snapshot() after each: ${(best.snapshot / 1000).toFixed(3)} s`);
const pct = (x) => `${(100 * x / best.decode).toFixed(2)} %`;
console.log(`of decoding: metrics add ${pct(best.add)}   add + figures ${pct(best.add + best.figures)}   add + snapshot ${pct(best.add + best.snapshot)}`);

function countValues(segment) {
  let n = 0;
  for (const rig of segment.rigs) n += rig.loc.length + rig.boneRot.length + rig.boneOff.length + rig.boneLen.length;
  return n;
}
