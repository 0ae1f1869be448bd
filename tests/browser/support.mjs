// Shared helpers of the browser tests: fixtures made with the real native CLI (`rigstream encode`
// / `dump`), a rigstream server on an ephemeral port, Debian's Chromium through playwright-core,
// and forward kinematics written here from docs/skeleton.md (independent of the player's code).
import { execFileSync, spawnSync } from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { createRigServer } from '../../web/server/server.mjs';

export const root = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..', '..');
export const cli = process.env.RIGSTREAM_CLI || path.join(root, 'build', 'rigstream');

export const CHROMIUM_ARGS = ['--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--headless', '--no-sandbox',
  '--disable-gpu', '--disable-background-networking', '--disable-component-update', '--disable-sync', '--no-first-run'];

/** A fresh temporary directory, removed at process exit. */
export function tempDir(prefix = 'rigstream-browser-') {
  const dir = fs.mkdtempSync(path.join(os.tmpdir(), prefix));
  process.on('exit', () => fs.rmSync(dir, { recursive: true, force: true }));
  return dir;
}

function requireCli() {
  if (!fs.existsSync(cli)) throw new Error(`native CLI not found at ${cli}: run tools/native-build.sh build (or set RIGSTREAM_CLI)`);
}

/** Encodes a segment given in the `dump` format (docs/cli.md) with `rigstream encode`; returns
 *  the written segment's path. */
export function encodeSegment(raw, outFile, extraArgs = []) {
  requireCli();
  const rawFile = `${outFile}.raw.json`;
  fs.writeFileSync(rawFile, JSON.stringify(raw));
  const r = spawnSync(cli, ['encode', rawFile, '-o', outFile, ...extraArgs], { encoding: 'utf8' });
  fs.rmSync(rawFile, { force: true });
  if (r.status !== 0) throw new Error(`rigstream encode failed (${r.status}): ${r.stderr}`);
  return outFile;
}

/** The decoded values of a segment file, as printed by `rigstream dump` (the native decoder). */
export function dumpSegment(file) {
  requireCli();
  const r = spawnSync(cli, ['dump', file], { encoding: 'utf8', maxBuffer: 1 << 28 });
  if (r.status !== 0) throw new Error(`rigstream dump failed (${r.status}): ${r.stderr}`);
  return JSON.parse(r.stdout);
}

/** A deterministic pseudo-random generator (mulberry32) so fixtures are reproducible. */
export function rng(seed) {
  let a = seed >>> 0;
  return () => {
    a = (a + 0x6d2b79f5) >>> 0;
    let t = a;
    t = Math.imul(t ^ (t >>> 15), t | 1);
    t ^= t + Math.imul(t ^ (t >>> 7), t | 61);
    return ((t ^ (t >>> 14)) >>> 0) / 4294967296;
  };
}

function axisAngle(ax, ay, az, angle) {
  const n = Math.hypot(ax, ay, az) || 1;
  const s = Math.sin(angle / 2);
  return [(ax / n) * s, (ay / n) * s, (az / n) * s, Math.cos(angle / 2)];
}

/**
 * A humanoid rig in the dump format with smooth random motion on [startFrame, endFrame]:
 * options {seed, withLengths, withOffsets, x (root x), amplitude (radians)}.
 */
export function humanoidRig(id, startFrame, endFrame, options = {}) {
  const rand = rng(options.seed ?? 1);
  const frames = endFrame - startFrame + 1;
  const amp = options.amplitude ?? 0.6;
  const axes = Array.from({ length: 20 }, () => [rand() - 0.5, rand() - 0.5, rand() - 0.5]);
  const phases = Array.from({ length: 20 }, () => rand() * Math.PI * 2);
  const loc = [], boneRot = [], boneOff = [];
  for (let f = startFrame; f <= endFrame; f++) {
    const t = f / 30;
    loc.push((options.x ?? 0) + 0.8 * Math.sin(t), 1.0 + 0.05 * Math.sin(3 * t), 0.5 * Math.cos(t));
    for (let j = 0; j < 20; j++) {
      const q = axisAngle(...axes[j], amp * Math.sin(2 * t + phases[j]));
      // scale: zfp output is never exactly unit length anyway; the player must normalise
      const s = 1 + 0.02 * Math.sin(t + j);
      boneRot.push(q[0] * s, q[1] * s, q[2] * s, q[3] * s);
    }
    if (options.withOffsets) {
      const w = 0.02 * Math.sin(t);
      boneOff.push(-0.1 + w, -0.02, 0.01, 0.1 + w, -0.02, 0.01, -0.18, -0.02 + w, 0.0, 0.18, -0.02 + w, 0.0);
    }
  }
  const boneLen = options.withLengths ? Array.from({ length: 20 }, (_, j) => 0.08 + 0.3 * rand() + (j === 1 || j === 2 ? 0.15 : 0)) : [];
  return { id, type: options.type ?? 'humanoid', name: options.name ?? `Player ${id}`, startFrame, endFrame,
    numRot: 20, numOff: options.withOffsets ? 4 : 0, numLen: options.withLengths ? 20 : 0, loc, boneRot, boneOff, boneLen,
    frames };
}

/** A ball rig with a spinning orientation. */
export function ballRig(id, startFrame, endFrame) {
  const loc = [], boneRot = [];
  for (let f = startFrame; f <= endFrame; f++) {
    const t = f / 30;
    loc.push(2 * Math.cos(t), 0.11 + Math.abs(Math.sin(2 * t)), 2 * Math.sin(t));
    boneRot.push(...axisAngle(1, 0.3, 0, 3 * t));
  }
  return { id, type: 'ball', name: 'ball', startFrame, endFrame, numRot: 1, numOff: 0, numLen: 0, loc, boneRot, boneOff: [], boneLen: [] };
}

/** A segment in the dump format holding `rigs` (each with its own range inside the segment's). */
export function rawSegment(startFrame, endFrame, rigs) {
  return { version: '0.3.0', startFrame, endFrame, fps: 30, rigs: rigs.map(({ frames, ...r }) => r) };
}

/** Writes a manifest (docs/manifest.md) atomically. */
export function writeManifest(file, manifest) {
  fs.writeFileSync(`${file}.tmp`, JSON.stringify(manifest));
  fs.renameSync(`${file}.tmp`, file);
}

// --- forward kinematics per docs/skeleton.md, from decoded (dump) arrays.
const PARENTS = [-1, 0, 1, 2, 3, 0, 5, 6, 7, 0, 9, 10, 11, 12, 13, 11, 15, 16, 11, 18];
const rotZ = (a) => axisAngle(0, 0, 1, a);
const rotX = (a) => axisAngle(1, 0, 0, a);
const REST = PARENTS.map((_, i) => ({ 1: rotZ(Math.PI), 5: rotZ(Math.PI), 12: rotZ(Math.PI / 2), 15: rotZ(-Math.PI / 2),
  3: rotX((7 * Math.PI) / 18), 7: rotX((7 * Math.PI) / 18), 4: rotX(Math.PI / 9), 8: rotX(Math.PI / 9) }[i] ?? [0, 0, 0, 1]));

export function qmul(a, b) {
  return [
    a[3] * b[0] + a[0] * b[3] + a[1] * b[2] - a[2] * b[1],
    a[3] * b[1] - a[0] * b[2] + a[1] * b[3] + a[2] * b[0],
    a[3] * b[2] + a[0] * b[1] - a[1] * b[0] + a[2] * b[3],
    a[3] * b[3] - a[0] * b[0] - a[1] * b[1] - a[2] * b[2],
  ];
}
export function qrotate(q, v) {
  const p = qmul(qmul(q, [v[0], v[1], v[2], 0]), [-q[0], -q[1], -q[2], q[3]]);
  return [p[0], p[1], p[2]];
}
export function qnormalize(q) {
  const n = Math.hypot(...q);
  return n > 1e-12 ? q.map((x) => x / n) : [0, 0, 0, 1];
}
const add = (a, b) => [a[0] + b[0], a[1] + b[1], a[2] + b[2]];

/**
 * Joint world positions of a humanoid: `quats` 20 xyzw (normalised here), `loc` [x,y,z],
 * `lengths` 20, `offsets` 4 world vectors or null, `defaultOffsets` 4 vectors (model frame).
 */
export function humanoidFk(quats, loc, lengths, offsets, defaultOffsets) {
  const W = new Array(20), P = new Array(20);
  for (let i = 0; i < 20; i++) {
    const q = qnormalize(quats[i]);
    W[i] = i === 0 ? q : qmul(qmul(W[PARENTS[i]], REST[i]), q);
  }
  P[0] = loc;
  for (let i = 1; i < 20; i++) {
    const p = PARENTS[i];
    if (i === 1 || i === 5) {
      const k = i === 1 ? 0 : 1;
      P[i] = add(P[0], offsets ? offsets[k] : qrotate(W[0], defaultOffsets[k]));
    } else if (i === 12 || i === 15) {
      const k = i === 12 ? 2 : 3;
      P[i] = add(P[18] ?? add(P[11], qrotate(W[11], [0, lengths[11], 0])), offsets ? offsets[k] : qrotate(W[11], defaultOffsets[k]));
    } else {
      P[i] = add(P[p], qrotate(W[p], [0, lengths[p], 0]));
    }
  }
  return P;
}

/** FK of rig `rig` (dump format) at absolute frame `frame`. */
export function fkAtFrame(rig, frame, defaults) {
  const k = frame - rig.startFrame;
  if (rig.numRot !== 20) {
    return [[rig.loc[k * 3], rig.loc[k * 3 + 1], rig.loc[k * 3 + 2]]];
  }
  const quats = Array.from({ length: 20 }, (_, j) => rig.boneRot.slice((k * 20 + j) * 4, (k * 20 + j) * 4 + 4));
  const loc = rig.loc.slice(k * 3, k * 3 + 3);
  const lengths = Array.from({ length: 20 }, (_, j) => (j < rig.numLen ? rig.boneLen[j] : defaults.lengths[j]));
  const offsets = rig.numOff >= 4 ? [0, 1, 2, 3].map((o) => rig.boneOff.slice((k * rig.numOff + o) * 3, (k * rig.numOff + o) * 3 + 3)) : null;
  return humanoidFk(quats, loc, lengths, offsets, defaults.offsets);
}

/** Largest distance between two lists of points. */
export function maxDistance(a, b) {
  if (a.length !== b.length) return Infinity;
  let worst = 0;
  for (let i = 0; i < a.length; i++) worst = Math.max(worst, Math.hypot(a[i][0] - b[i][0], a[i][1] - b[i][1], a[i][2] - b[i][2]));
  return worst;
}

// --- server and browser

/** Starts a rigstream server on 127.0.0.1 with an ephemeral port serving `dataDir` at
 *  /examples/data/. Returns {base, server, close()}. */
export async function startServer(dataDir, options = {}) {
  const server = createRigServer({ root, dataDir, ...options });
  await new Promise((resolve) => server.listen(0, '127.0.0.1', resolve));
  const base = `http://127.0.0.1:${server.address().port}`;
  return { base, server, close: () => new Promise((resolve) => server.close(resolve)) };
}

/** Launches Debian's Chromium headless (never a downloaded browser). */
export async function launchBrowser() {
  const { chromium } = await import('playwright-core');
  const executablePath = process.env.RIGSTREAM_CHROMIUM || '/usr/bin/chromium';
  if (!fs.existsSync(executablePath)) throw new Error(`${executablePath} not found: install Debian's chromium (tools/setup.sh)`);
  return chromium.launch({ executablePath, args: CHROMIUM_ARGS, headless: true });
}

/** Opens the viewer on `src` and waits for window.rigstreamViewer.ready. Collects console errors
 *  and page errors in page.problems. */
export async function openViewer(browser, base, src, query = '', viewport = { width: 960, height: 600 }) {
  const page = await browser.newPage({ viewport });
  page.problems = [];
  page.on('pageerror', (err) => page.problems.push(`pageerror: ${err.message}`));
  page.on('console', (msg) => { if (msg.type() === 'error') page.problems.push(`console: ${msg.text()}`); });
  const url = `${base}/?src=${encodeURIComponent(src)}${query ? `&${query}` : ''}`;
  await page.goto(url);
  await page.waitForFunction(() => window.rigstreamViewer && window.rigstreamViewer.ready, null, { timeout: 30000 });
  await page.evaluate(() => window.rigstreamViewer.ready);
  return page;
}

/** Joint positions of every rig in the viewer at `frame` (paused there). */
export async function stateAt(page, frame) {
  return page.evaluate(async (f) => {
    const v = window.rigstreamViewer;
    v.pause();
    await v.seek(f);
    return v.state();
  }, frame);
}

// --- producers that write a folder (docs/manifest.md, "Producers that write a folder")

const BASE64_FIELDS = new Set(['loc', 'boneRot', 'rot', 'boneOff', 'boneLen']);

/**
 * A segment (parsed rig JSON) serialised as the reference producer writes it: keys sorted at
 * every level, `", "` and `": "` separators, integral `fps` as `30.0`, and with `nul` every
 * base64 payload ending in "\u0000".
 */
export function producerJson(value, { nul = false } = {}) {
  const write = (v, key) => {
    if (v === null || typeof v === 'boolean') return JSON.stringify(v);
    if (Array.isArray(v)) return `[${v.map((x) => write(x, null)).join(', ')}]`;
    if (typeof v === 'object') return `{${Object.keys(v).sort().map((k) => `${JSON.stringify(k)}: ${write(v[k], k)}`).join(', ')}}`;
    if (typeof v === 'number') return key === 'fps' && Number.isInteger(v) ? `${v}.0` : JSON.stringify(v);
    return JSON.stringify(nul && BASE64_FIELDS.has(key) ? `${v}\0` : v);
  };
  return write(value, null);
}

/** Does `cli` have the `manifest` command (`rigstream manifest --help` exits 0)? */
export function cliHasManifest(command = cli) {
  return fs.existsSync(command) && spawnSync(command, ['manifest', '--help'], { encoding: 'utf8', timeout: 10000 }).status === 0;
}

/** Throws, naming what to build, unless the CLI has `manifest`. */
export function requireManifestCli() {
  if (!cliHasManifest()) throw new Error(`${cli} has no \`rigstream manifest\` command: rebuild it (tools/native-build.sh build) or set RIGSTREAM_CLI`);
}

/** Do the native CLI (`dump`) and the WASM package (dist/, what the viewer runs) both decode `text`? */
export async function decodersAccept(text, dir) {
  const file = path.join(dir, `probe-${process.pid}-${Math.random().toString(36).slice(2)}.json`);
  fs.writeFileSync(file, text);
  const native = spawnSync(cli, ['dump', file], { encoding: 'utf8', maxBuffer: 1 << 28 }).status === 0;
  fs.rmSync(file, { force: true });
  const { createDecoder } = await import(path.join(root, 'dist', 'node.js'));
  const decoder = await createDecoder();
  let wasm = true;
  try { decoder.decode(new TextEncoder().encode(text)).free(); } catch { wasm = false; }
  return native && wasm;
}

/**
 * One segment in the dump format holding the frames of several (dumped, consecutive) segments:
 * every rig's arrays concatenated in frame order. A rig must be present, with the same lengths,
 * in a contiguous run of the segments (one rig entry has one frame range).
 */
export function concatDumps(dumps) {
  const rigs = new Map();
  for (const d of dumps) {
    for (const r of d.rigs ?? []) {
      const prev = rigs.get(r.id);
      if (!prev) { rigs.set(r.id, { ...r, loc: [...r.loc], boneRot: [...r.boneRot], boneOff: [...r.boneOff] }); continue; }
      if (r.startFrame !== prev.endFrame + 1) throw new Error(`concatDumps: rig ${r.id} has a gap before frame ${r.startFrame}`);
      if (JSON.stringify(r.boneLen) !== JSON.stringify(prev.boneLen)) throw new Error(`concatDumps: rig ${r.id} changes its boneLen at frame ${r.startFrame}`);
      prev.endFrame = r.endFrame;
      prev.loc.push(...r.loc);
      prev.boneRot.push(...r.boneRot);
      prev.boneOff.push(...r.boneOff);
    }
  }
  return { version: dumps[0].version, startFrame: dumps[0].startFrame, endFrame: dumps[dumps.length - 1].endFrame, fps: dumps[0].fps, rigs: [...rigs.values()] };
}

/**
 * Runs the real `npm start` server (web/server/main.mjs) on a loopback port (default: a free one),
 * without the live simulator, with `args` added. Resolves {base, stdout, stderr (lines so far,
 * each with the time it arrived), stop()} once it listens; stop() sends SIGTERM and waits for the
 * exit. `checkout` runs another checkout's server (the benches compare two), `cliPath` another CLI.
 */
export async function startServerProcess(args, { timeoutMs = 30000, checkout = root, cliPath = cli, port = 0 } = {}) {
  const { spawn } = await import('node:child_process');
  const child = spawn(process.execPath, [path.join(checkout, 'web', 'server', 'main.mjs'), '--host', '127.0.0.1',
    '--port', String(port), '--no-live', '--cli', cliPath, ...args], { stdio: ['ignore', 'pipe', 'pipe'] });
  const killAtExit = () => child.kill('SIGKILL');
  process.on('exit', killAtExit);
  const stdout = [], stderr = [];
  const exited = new Promise((resolve) => child.on('close', (code, signal) => { process.off('exit', killAtExit); resolve({ code, signal }); }));
  const collect = (stream, into) => {
    let rest = '';
    stream.setEncoding('utf8');
    stream.on('data', (chunk) => {
      const lines = (rest + chunk).split('\n');
      rest = lines.pop();
      for (const line of lines) into.push({ line, at: Date.now() });
    });
  };
  collect(child.stdout, stdout);
  collect(child.stderr, stderr);
  const stop = async () => {
    if (child.exitCode === null && child.signalCode === null) child.kill('SIGTERM');
    const killer = setTimeout(() => child.kill('SIGKILL'), 8000);
    const result = await exited;
    clearTimeout(killer);
    return result;
  };
  const deadline = Date.now() + timeoutMs;
  for (;;) {
    const hit = stdout.map((l) => /(http:\/\/127\.0\.0\.1:\d+)\//.exec(l.line)).find(Boolean);
    if (hit) return { base: hit[1], child, stdout, stderr, stop, exited };
    if (child.exitCode !== null || Date.now() > deadline) {
      await stop();
      throw new Error(`server did not start (${child.exitCode ?? 'timeout'}): ${stderr.map((l) => l.line).join('\n')}`);
    }
    await new Promise((resolve) => setTimeout(resolve, 50));
  }
}

/** "abc1234" or "abc1234 + uncommitted changes": which code a benchmark measured. */
export function describeCheckout(dir) {
  try {
    const git = (...args) => execFileSync('git', ['-C', dir, ...args], { encoding: 'utf8', stdio: ['ignore', 'pipe', 'ignore'] }).trim();
    const dirty = git('status', '--porcelain', '--untracked-files=no');
    return `${git('rev-parse', '--short', 'HEAD')}${dirty ? ' + uncommitted changes' : ''}`;
  } catch {
    return 'not a git checkout';
  }
}

// For a program that starts servers and browsers: `stopAll` runs and the process exits 1 when it
// is still going after `seconds`, or 130 on SIGINT/SIGTERM. Returns the timer (clearTimeout it).
export function stopOnDeadlineOrSignal(name, seconds, stopAll) {
  const deadline = setTimeout(async () => {
    process.stderr.write(`${name}: not done after ${seconds} s, stopping\n`);
    await stopAll();
    process.exit(1);
  }, seconds * 1000);
  for (const signal of ['SIGINT', 'SIGTERM']) process.on(signal, async () => { await stopAll(); process.exit(130); });
  return deadline;
}
