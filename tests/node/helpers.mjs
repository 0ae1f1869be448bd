// Shared helpers of the node --test suites: an independent segment generator (raw floats compressed
// by Debian's `zfp` command-line tool, i.e. libzfp, and base64-encoded here), libzfp's own
// decompression as the oracle, the native CLI, and bitwise comparison.
import { execFileSync, spawnSync } from 'node:child_process';
import { mkdtempSync, readFileSync, rmSync, writeFileSync, existsSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join, resolve, dirname } from 'node:path';
import { fileURLToPath } from 'node:url';
import { before, after } from 'node:test';
import { createDecoder, simdSupported } from 'rigstream';

export const ROOT = resolve(dirname(fileURLToPath(import.meta.url)), '../..');

/** The native CLI: $RIGSTREAM_CLI, else build/rigstream (what tools/test.sh builds). */
export function cliPath() {
  const path = process.env.RIGSTREAM_CLI || join(ROOT, 'build/rigstream');
  if (!existsSync(path)) throw new Error(`native CLI not found at ${path}: build it (tools/native-build.sh build) or set RIGSTREAM_CLI`);
  return path;
}

/** Runs the CLI; returns { status, stdout, stderr }. */
export function runCli(args, input) {
  const result = spawnSync(cliPath(), args, { input, encoding: 'utf8', maxBuffer: 1 << 30 });
  return { status: result.status, stdout: result.stdout, stderr: result.stderr };
}

/** A temporary directory removed by the returned cleanup function. */
export function tempDir() {
  const dir = mkdtempSync(join(tmpdir(), 'rigstream-node-'));
  return { dir, cleanup: () => rmSync(dir, { recursive: true, force: true }) };
}

/** Registers before/after hooks that open both module variants ({scalar}, plus {simd} where the
 *  engine has WASM SIMD) and a temporary folder; returns {decoders, tmp} for the tests (filled in
 *  by the time they run). */
export function bothModules() {
  const state = { decoders: {}, tmp: null };
  before(async () => {
    state.tmp = tempDir();
    state.decoders.scalar = await createDecoder({ simd: false });
    if (simdSupported()) state.decoders.simd = await createDecoder({ simd: true });
  });
  after(() => {
    for (const decoder of Object.values(state.decoders)) decoder.destroy();
    state.tmp.cleanup();
  });
  return state;
}

/** Deterministic PRNG (mulberry32) so failures reproduce from the seed in the test name. */
export function random(seed) {
  let state = seed >>> 0;
  const next = () => {
    state = (state + 0x6d2b79f5) >>> 0;
    let t = state;
    t = Math.imul(t ^ (t >>> 15), t | 1);
    t ^= t + Math.imul(t ^ (t >>> 7), t | 61);
    return ((t ^ (t >>> 14)) >>> 0) / 4294967296;
  };
  return {
    next,
    int: (lo, hi) => lo + Math.floor(next() * (hi - lo + 1)),
    pick: (items) => items[Math.floor(next() * items.length)],
  };
}

function bytesOf(buffer) {
  return new Uint8Array(buffer.buffer, buffer.byteOffset, buffer.byteLength).slice();
}

/**
 * Compresses `values` (numbers) with the zfp CLI (libzfp) into one stream with a full header.
 * shape: [nx] .. [nx, ny, nz, nw]; mode: { accuracy } | { precision } | { rate } | { reversible }
 * | { expert: [minbits, maxbits, maxprec, minexp] }; double: compress as float64.
 * Returns { stream: Uint8Array, decoded: Float32Array } where decoded is libzfp's decompression
 * (float64 fields rounded to float32, as the decoder's contract says).
 */
export function zfpCompress(dir, values, shape, mode, double = false) {
  const raw = double ? new Float64Array(values) : new Float32Array(values);
  const rawPath = join(dir, 'field.raw');
  const zfpPath = join(dir, 'field.zfp');
  const outPath = join(dir, 'field.out');
  writeFileSync(rawPath, new Uint8Array(raw.buffer));
  const modeArgs = mode.accuracy !== undefined ? ['-a', String(mode.accuracy)]
    : mode.precision !== undefined ? ['-p', String(mode.precision)]
      : mode.rate !== undefined ? ['-r', String(mode.rate)]
        : mode.reversible ? ['-R']
          : ['-c', ...mode.expert.map(String)];
  execFileSync('zfp', ['-q', '-h', double ? '-d' : '-f', `-${shape.length}`, ...shape.map(String),
    ...modeArgs, '-i', rawPath, '-z', zfpPath]);
  execFileSync('zfp', ['-q', '-h', '-z', zfpPath, '-o', outPath]);
  const stream = bytesOf(readFileSync(zfpPath));
  const out = bytesOf(readFileSync(outPath));
  const decoded = double ? Float32Array.from(new Float64Array(out.buffer)) : new Float32Array(out.buffer);
  return { stream, decoded };
}

function smooth(rng, count, scale) {
  const phase = rng.next() * 6.28;
  const speed = 0.01 + rng.next() * 0.2;
  const out = new Array(count);
  for (let i = 0; i < count; i++) out[i] = scale * Math.sin(phase + i * speed) + scale * 0.1 * (rng.next() - 0.5);
  return out;
}

const MODES = [
  { accuracy: 1e-4 }, { accuracy: 1e-2 }, { precision: 18 }, { rate: 12 }, { reversible: true },
  { expert: [1, 400, 30, -20] },
];

function shapeFor(rng, components, frames) {
  const count = components * frames;
  const choices = [[count], [components, frames]];
  if (components % 4 === 0 && components > 4) choices.push([4, components / 4, frames]);
  if (components % 3 === 0 && components > 3) choices.push([3, components / 3, frames]);
  return rng.pick(choices);
}

/**
 * A random segment built without any project code. Returns { json, expected } where expected is
 * { version, startFrame, endFrame, fps, rigs: [{ id, type, name, startFrame, endFrame, numRot,
 * numOff, numLen, loc, boneRot, boneOff, boneLen }] } with libzfp's decoded Float32Arrays.
 */
export function randomSegment(seed, dir, { maxRigs = 4, maxFrames = 40 } = {}) {
  const rng = random(seed);
  const startFrame = rng.int(-50, 1000);
  const endFrame = startFrame + rng.int(0, maxFrames - 1);
  const fps = rng.pick([24, 25, 29.97, 30, 60]);
  const rigCount = rng.int(1, maxRigs);
  const rigs = [];
  const expectedRigs = [];
  for (let r = 0; r < rigCount; r++) {
    const kind = rng.pick(['humanoid', 'ball', 'other']);
    const numRot = kind === 'humanoid' ? 20 : kind === 'ball' ? 1 : rng.int(0, 5);
    const numOff = kind === 'humanoid' ? rng.pick([0, 4]) : kind === 'other' ? rng.int(0, 3) : 0;
    const numLen = kind === 'humanoid' ? rng.pick([0, 20]) : kind === 'other' ? rng.int(0, 4) : 0;
    let rs = startFrame, re = endFrame;
    const ownRange = rng.next() < 0.3;
    if (ownRange) {
      rs = rng.int(startFrame, endFrame);
      re = rng.int(rs, endFrame);
    }
    const frames = re - rs + 1;
    const rig = { id: `rig-${r}-${seed}`, type: kind === 'other' ? 'stick' : kind, name: `Jöhnny "${r}" ✓` };
    if (ownRange) { rig.startFrame = rs; rig.endFrame = re; }
    const exp = { id: rig.id, type: rig.type, name: rig.name, startFrame: rs, endFrame: re, numRot, numOff, numLen };
    const field = (name, components, groups, scale) => {
      const count = components * groups;
      if (count === 0) { exp[name] = new Float32Array(0); return; }
      const shape = groups === 1 ? [count] : shapeFor(rng, components, groups);
      const { stream, decoded } = zfpCompress(dir, smooth(rng, count, scale), shape, rng.pick(MODES), rng.next() < 0.25);
      rig[name === 'boneRot' && rng.next() < 0.2 ? 'rot' : name] = Buffer.from(stream).toString('base64');
      exp[name] = decoded;
    };
    field('loc', 3, frames, 20);
    field('boneRot', numRot * 4, frames, 1);
    field('boneOff', numOff * 3, frames, 0.3);
    field('boneLen', numLen, 1, 0.5);
    if (numRot || rng.next() < 0.5) rig.numRot = numRot;
    if (numOff || rng.next() < 0.5) rig.numOff = numOff;
    if (numLen || rng.next() < 0.5) rig.numLen = numLen;
    rigs.push(rig);
    expectedRigs.push(exp);
  }
  const doc = { version: rng.pick(['0.3.0', '0.3.1']), header: { startFrame, endFrame, fps }, rigs };
  return {
    json: JSON.stringify(doc, null, rng.next() < 0.5 ? 1 : 0),
    expected: { version: doc.version, startFrame, endFrame, fps, rigs: expectedRigs },
  };
}

/** Index of the first element whose bits differ (Object.is on float32 values), or -1. */
export function firstBitDifference(a, b) {
  if (a.length !== b.length) return Math.min(a.length, b.length);
  const ua = new Uint32Array(a.buffer, a.byteOffset, a.length);
  const ub = new Uint32Array(b.buffer, b.byteOffset, b.length);
  for (let i = 0; i < ua.length; i++) if (ua[i] !== ub[i]) return i;
  return -1;
}

/** Parses `rigstream dump` JSON; float arrays become Float32Arrays (null entries -> NaN). */
export function parseDump(text) {
  const doc = JSON.parse(text);
  for (const rig of doc.rigs) {
    for (const name of ['loc', 'boneRot', 'boneOff', 'boneLen']) {
      rig[name] = Float32Array.from(rig[name], (v) => (v === null ? NaN : v));
    }
  }
  return doc;
}

/** A segment JSON text with one ball rig, loc compressed by libzfp (for small hand-made cases). */
export function ballSegment(dir, frames = 30, extra = {}) {
  const values = Array.from({ length: frames * 3 }, (_, i) => Math.sin(i * 0.1));
  const { stream, decoded } = zfpCompress(dir, values, [3, frames], { accuracy: 1e-4 });
  const doc = {
    version: '0.3.0', header: { startFrame: 0, endFrame: frames - 1, fps: 30 },
    rigs: [{ id: 'ball', type: 'ball', name: 'ball', loc: Buffer.from(stream).toString('base64'), ...extra }],
  };
  return { doc, json: JSON.stringify(doc), decoded, stream };
}
