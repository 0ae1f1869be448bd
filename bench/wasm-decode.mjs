// Benchmark (not a test): decode throughput of the WASM decoder in Node (SIMD and scalar) against
// the native decoder (`rigstream decode FILE --repeat N`) on the same segments, and against a
// pure-JS baseline of the part that is not zfp (JSON.parse + base64 decoding), plus the sizes of
// every .wasm and .js file in dist/.
//
// Usage: node bench/wasm-decode.mjs [--cli build/rigstream] [--quick]
// Every cell is the best of ROUNDS (11) rounds; within a row the rounds of all columns alternate.
// Native and WASM rounds each run in a process of their own (the WASM one warms up for 1.5 s): on
// this VM the same build's speed moves by up to 1.5x from one process to the next, so a single
// long-lived WASM process against the best of several native ones was a draw of luck against
// WASM. (Internally: `--round simd|scalar FILE SECONDS` is one WASM round, printing decodes/s.)
// Segments: realistic motion (smooth root paths, normalised joint quaternions from slowly varying
// angles) of 22 humanoids + a ball, encoded by the native encoder (libzfp) in several settings.
import { execFileSync } from 'node:child_process';
import { mkdtempSync, readdirSync, readFileSync, rmSync, writeFileSync, statSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join, resolve, dirname } from 'node:path';
import { fileURLToPath } from 'node:url';
import { gzipSync } from 'node:zlib';
import { performance } from 'node:perf_hooks';
import { createDecoder } from 'rigstream';

const root = resolve(dirname(fileURLToPath(import.meta.url)), '..');
const args = process.argv.slice(2);

if (args[0] === '--round') {  // one WASM round in this process: warm up, then decodes/s
  const [, variant, file, seconds] = args;
  const decoder = await createDecoder({ simd: variant === 'simd' });
  const bytes = new Uint8Array(readFileSync(file));
  const decode = () => decoder.decode(bytes).free();
  const warmUp = performance.now();
  // Until V8 has tiered every hot function up from Liftoff to TurboFan, as in a long-running
  // player: the segment walk, the largest function, is queued only once its tiering budget is
  // spent and takes 0.2 s to compile here (--trace-wasm-compilation-times); after a 0.5 s
  // warm-up some rounds of the 1 s rate-16 segment still ran its baseline code (1.5-1.6 ms
  // against 1.0-1.3 ms per decode).
  while (performance.now() - warmUp < 1500) decode();
  console.log(String(jsRound(decode, Number(seconds))));
  process.exit(0);  // (stdout to a pipe is synchronous on Linux: the line is out)
}

const cli = resolve(args.includes('--cli') ? args[args.indexOf('--cli') + 1] : join(root, 'build/rigstream'));
const quick = args.includes('--quick');
const ROUND_SECONDS = quick ? 0.15 : 0.3;
const ROUNDS = quick ? 3 : 11;

function quaternion(ax, ay, az) {  // from XYZ angles: a smooth, normalised rotation
  const [cx, sx, cy, sy, cz, sz] = [Math.cos(ax / 2), Math.sin(ax / 2), Math.cos(ay / 2), Math.sin(ay / 2), Math.cos(az / 2), Math.sin(az / 2)];
  return [sx * cy * cz - cx * sy * sz, cx * sy * cz + sx * cy * sz, cx * cy * sz - sx * sy * cz, cx * cy * cz + sx * sy * sz];
}

function rawMatch(frames) {
  const rigs = [];
  for (let r = 0; r < 23; r++) {
    const ball = r === 22;
    const numRot = ball ? 1 : 20;
    const loc = [], boneRot = [], boneOff = [];
    for (let f = 0; f < frames; f++) {
      const t = f / 30;
      loc.push(20 * Math.sin(0.1 * t + r), ball ? Math.abs(3 * Math.sin(2 * t)) : 0.95 + 0.02 * Math.sin(9 * t), 10 * Math.cos(0.13 * t + r));
      for (let j = 0; j < numRot; j++) {
        boneRot.push(...quaternion(0.6 * Math.sin(6 * t + j), 0.2 * Math.sin(1.3 * t + r + j), 0.3 * Math.cos(6 * t + 0.5 * j)));
      }
      if (!ball) for (let k = 0; k < 4; k++) boneOff.push(k < 2 ? (k ? 0.1 : -0.1) : (k === 2 ? -0.18 : 0.18), -0.05, 0.01 * Math.sin(t));
    }
    rigs.push({ id: `p${r}`, type: ball ? 'ball' : 'humanoid', name: `player ${r}`, startFrame: 0,
      endFrame: frames - 1, numRot, numOff: ball ? 0 : 4, numLen: ball ? 0 : 20, loc, boneRot, boneOff,
      boneLen: ball ? [] : Array.from({ length: 20 }, (_, j) => 0.1 + 0.02 * j) });
  }
  return { version: '0.3.0', startFrame: 0, endFrame: frames - 1, fps: 30, rigs };
}

// A round of `fn`: calls per second over about `seconds` (calibrated on its first use).
function jsRound(fn, seconds = ROUND_SECONDS) {
  if (!fn.perRound) {
    const start = performance.now();
    let calibration = 0;
    while (performance.now() - start < 50) { fn(); calibration++; }
    fn.perRound = Math.max(1, Math.round((calibration / 0.05) * seconds));
  }
  const t0 = performance.now();
  for (let i = 0; i < fn.perRound; i++) fn();
  return fn.perRound / ((performance.now() - t0) / 1000);
}

// A round of the native CLI, in segments/s: one SegmentDecoder for all decodes (as an rs_decoder,
// and so the WASM decoder, works), or with `extra` = ['--no-reuse'] a new JSON parser per decode.
// Rounds last about ROUND_SECONDS, as the WASM ones: the repeat count comes from the rate of the
// previous round of the same kind (the first one guesses 300 MB/s).
const nativeRates = new Map();
function nativeRound(file, bytes, extra = []) {
  const key = [file, ...extra].join(' ');
  const rate = nativeRates.get(key) ?? 300e6 / bytes;
  const repeat = Math.max(10, Math.round(ROUND_SECONDS * rate));
  const out = execFileSync(cli, ['decode', file, '--repeat', String(repeat), ...extra], { encoding: 'utf8' });
  const match = out.match(/([\d.e+]+) segments\/s/);
  if (!match) throw new Error(`unexpected output of rigstream decode: ${out}`);
  nativeRates.set(key, Number(match[1]));
  return Number(match[1]);
}

// A WASM round in a fresh process (see the top of this file), in segments/s.
function wasmRound(variant, file) {
  const out = execFileSync(process.execPath, [fileURLToPath(import.meta.url), '--round', variant, file, String(ROUND_SECONDS)],
    { encoding: 'utf8' });
  const rate = Number(out.trim());
  if (!(rate > 0)) throw new Error(`unexpected output of a WASM round: ${out}`);
  return rate;
}

// Best rate of each of the given rounds over ROUNDS; the rounds of all of them alternate, so a
// change of machine load (the machine is shared) hits every column of a row alike.
function bestRates(rounds) {
  const best = rounds.map(() => 0);
  for (let round = 0; round < ROUNDS; round++) {
    rounds.forEach((run, i) => { best[i] = Math.max(best[i], run()); });
  }
  return best;
}

const B64 = new Uint8Array(256).fill(255);
'ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/'.split('').forEach((c, i) => { B64[c.charCodeAt(0)] = i; });
function base64Js(text) {  // a plain table decoder, the kind a pure-JS decoder would use
  const padding = text.endsWith('==') ? 2 : text.endsWith('=') ? 1 : 0;
  const out = new Uint8Array((text.length / 4) * 3 - padding);
  let o = 0;
  for (let i = 0; i < text.length; i += 4) {
    const n = (B64[text.charCodeAt(i)] << 18) | (B64[text.charCodeAt(i + 1)] << 12) |
      ((B64[text.charCodeAt(i + 2)] & 63) << 6) | (B64[text.charCodeAt(i + 3)] & 63);
    out[o++] = n >> 16;
    if (o < out.length) out[o++] = (n >> 8) & 255;
    if (o < out.length) out[o++] = n & 255;
  }
  return out;
}
function jsBaseline(text, decodeBase64) {
  const doc = JSON.parse(text);
  let bytes = 0;
  for (const rig of doc.rigs) {
    for (const key of ['loc', 'boneRot', 'boneOff', 'boneLen']) if (rig[key]) bytes += decodeBase64(rig[key]).length;
  }
  return bytes;
}

const dir = mkdtempSync(join(tmpdir(), 'rigstream-bench-'));
try {
  const settings = [
    ['accuracy 1e-4', []], ['accuracy 1e-3', ['--tolerance', '1e-3']], ['rate 16', ['--mode', 'rate', '--rate', '16']],
  ];
  const sizes = quick ? [30] : [30, 300];
  const decoders = { simd: await createDecoder({ simd: true }) };  // the rounds run in processes of their own
  const rows = [];
  for (const frames of sizes) {
    const rawPath = join(dir, `raw-${frames}.json`);
    writeFileSync(rawPath, JSON.stringify(rawMatch(frames)));
    for (const [label, options] of settings) {
      const file = join(dir, `seg-${frames}-${label.replace(/\W+/g, '_')}.json`);
      execFileSync(cli, ['encode', rawPath, '-o', file, ...options]);
      const bytes = new Uint8Array(readFileSync(file));
      const text = new TextDecoder().decode(bytes);
      const check = decoders.simd.decode(bytes);
      const values = check.rigs.reduce((sum, rig) => sum + rig.loc.length + rig.boneRot.length + rig.boneOff.length + rig.boneLen.length, 0);
      check.free();
      const jsBuffer = () => jsBaseline(text, (s) => Buffer.from(s, 'base64'));
      const jsTable = () => jsBaseline(text, base64Js);
      const [native, nativeFresh, simd, scalar, jsNative64, jsPure] = bestRates([
        () => nativeRound(file, bytes.length),
        () => nativeRound(file, bytes.length, ['--no-reuse']),
        () => wasmRound('simd', file),
        () => wasmRound('scalar', file),
        () => jsRound(jsBuffer),
        () => jsRound(jsTable),
      ]);
      rows.push({ segment: `23 rigs x ${frames} frames, ${label}`, kb: (bytes.length / 1024).toFixed(0), values, native, nativeFresh, simd, scalar, jsNative64, jsPure, bytes: bytes.length });
    }
  }
  const mb = (rate, bytes) => ((rate * bytes) / 1e6).toFixed(1);
  console.log('| segment | JSON KiB | native MB/s | native, new parser each MB/s | WASM SIMD MB/s | WASM scalar MB/s | SIMD / native | scalar / native | SIMD / scalar | JSON.parse + Buffer base64 MB/s | JSON.parse + JS base64 MB/s |');
  console.log('|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|');
  for (const r of rows) {
    console.log(`| ${r.segment} | ${r.kb} | ${mb(r.native, r.bytes)} | ${mb(r.nativeFresh, r.bytes)} | ${mb(r.simd, r.bytes)} | ${mb(r.scalar, r.bytes)} | ${(r.simd / r.native).toFixed(2)} | ${(r.scalar / r.native).toFixed(2)} | ${(r.simd / r.scalar).toFixed(2)} | ${mb(r.jsNative64, r.bytes)} | ${mb(r.jsPure, r.bytes)} |`);
  }
  console.log('\n| file | raw bytes | gzip -9 bytes |');
  console.log('|---|---:|---:|');
  // Every module and script dist/ holds (tools/build-wasm.sh decides which): the .wasm files first.
  const distFiles = readdirSync(join(root, 'dist')).filter((name) => /\.(wasm|m?js)$/.test(name))
    .sort((a, b) => (b.endsWith('.wasm') - a.endsWith('.wasm')) || (a < b ? -1 : a > b ? 1 : 0));
  for (const name of distFiles) {
    const path = join(root, 'dist', name);
    console.log(`| dist/${name} | ${statSync(path).size} | ${gzipSync(readFileSync(path), { level: 9 }).length} |`);
  }
  for (const decoder of Object.values(decoders)) decoder.destroy();
} finally {
  rmSync(dir, { recursive: true, force: true });
}
