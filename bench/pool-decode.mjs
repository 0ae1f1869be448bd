// Benchmark (not a test): a whole match decoded end to end (file read + decode + SegmentArrays)
// in Node by one main-thread decoder and by createWorkerDecoder({ workers: n }) for n = 1, 2, 4:
// wall time, values/s, speed-up over the main thread, and the CPU time of the whole process.
//
// Usage: node bench/pool-decode.mjs [--minutes 90] [--workers 1,2,4] [--in-flight K] [--cli build/rigstream]
//                                    [--dir DIR] [--simd | --scalar] [--echo] [--ceiling] [--no-release]
// The match is made by `rigstream simulate` (22 players and a ball, 30 fps, 1 s segments, fixed
// accuracy 1e-4) into a temporary folder that is removed afterwards (--dir DIR reuses or keeps
// one). The pool gets at most K decodes in flight per worker (default 4), enough to keep every
// worker busy while the main thread reads the next files; inputs are transferred, not copied.
// --echo adds rows for pools of bench/pool-echo-worker.mjs, which answer every decode with a
// copy of one decoded segment without decoding: the fixed cost of a round trip.
// --ceiling adds rows of n workers (bench/pool-ceiling-worker.mjs) that each decode 1/n of the
// match on their own, reading the files themselves and decoding, unpacking and releasing as the
// pool does, with no message per segment: what n workers reach on this machine without the
// pool's messages; and rows of the same workers decoding as the main thread does (decode(),
// toArrays(), free()).
// Every decoder runs twice, once keeping each result until the collector frees it, once handing
// it back with release() as soon as its values are counted (so later copies reuse its buffer);
// --no-release leaves out the second. Each is compared with the main thread used the same way.
// Before the timed rows, every decoder (and every pool) decodes the first 60 segments untimed.
import { execFileSync } from 'node:child_process';
import { existsSync, mkdtempSync, readdirSync, readFileSync, rmSync } from 'node:fs';
import { cpus, tmpdir } from 'node:os';
import { join, resolve, dirname } from 'node:path';
import { fileURLToPath } from 'node:url';
import { performance } from 'node:perf_hooks';
import { Worker } from 'node:worker_threads';
import { createDecoder, createWorkerDecoder } from 'rigstream';
import { startMeasure, valueCount } from './process-stats.mjs';

const root = resolve(dirname(fileURLToPath(import.meta.url)), '..');
const args = process.argv.slice(2);
const option = (name, fallback) => (args.includes(name) ? args[args.indexOf(name) + 1] : fallback);
const minutes = Number(option('--minutes', '90'));
const workerCounts = option('--workers', '1,2,4').split(',').map(Number);
const inFlightPerWorker = Number(option('--in-flight', '4'));
const cli = resolve(option('--cli', join(root, 'build/rigstream')));
const simd = !args.includes('--scalar');
const echo = args.includes('--echo');
const ceiling = args.includes('--ceiling');
const releaseModes = args.includes('--no-release') ? [false] : [false, true];
const WARM_SEGMENTS = 60;
if (!(minutes > 0) || workerCounts.some((n) => !(n >= 1 && n <= 64)) || !(inFlightPerWorker >= 1)) {
  console.error('usage: node bench/pool-decode.mjs [--minutes M] [--workers 1,2,4] [--in-flight K] [--cli PATH] [--dir DIR] [--scalar] [--echo] [--ceiling] [--no-release]');
  process.exit(2);
}

const keptDir = option('--dir', null);
const dir = keptDir ? resolve(keptDir) : mkdtempSync(join(tmpdir(), 'rigstream-pool-'));

function segmentFiles() {
  return readdirSync(dir).filter((name) => /^seg-\d+\.json$/.test(name)).sort().map((name) => join(dir, name));
}

function makeMatch() {
  if (keptDir && existsSync(dir) && segmentFiles().length === Math.round(minutes * 60)) return;
  const t0 = performance.now();
  execFileSync(cli, ['simulate', '--out', dir, '--seconds', String(minutes * 60)], { stdio: ['ignore', 'ignore', 'inherit'] });
  console.log(`made the match with rigstream simulate in ${((performance.now() - t0) / 1000).toFixed(1)} s`);
}

// Main thread: the same work a worker does (decode, toArrays(), free), plus the file reads.
async function mainThread(files, release) {
  const decoder = await createDecoder({ simd });
  decoder.decodeMany(files.slice(0, WARM_SEGMENTS).map((file) => readFileSync(file)));
  let values = 0, bytes = 0;
  const measured = startMeasure();
  for (const file of files) {
    const input = readFileSync(file);
    bytes += input.length;
    const segment = decoder.decode(input);
    const arrays = segment.toArrays();
    values += valueCount(arrays);
    segment.free();
    if (release) decoder.release(arrays);
  }
  const row = { ...measured(), values, bytes, segments: files.length };
  decoder.destroy();
  return row;
}

// Pool: files read on the main thread and handed over (transferred) as they are read, with at
// most `workers * inFlightPerWorker` decodes waiting; results counted as they arrive.
async function pool(files, workers, workerUrl, release) {
  const decoder = await createWorkerDecoder({ workers, simd, workerUrl });
  const limit = workers * inFlightPerWorker;
  for (let at = 0; at < WARM_SEGMENTS; at += limit) {
    await Promise.all(files.slice(at, Math.min(WARM_SEGMENTS, at + limit)).map((file) => decoder.decode(readFileSync(file))));
  }
  let values = 0, bytes = 0, next = 0;
  const measured = startMeasure();
  await new Promise((done, fail) => {
    let inFlight = 0;
    const submit = () => {
      while (inFlight < limit && next < files.length) {
        const input = readFileSync(files[next++]);
        const buffer = input.buffer.byteLength === input.length ? input : new Uint8Array(input);
        bytes += input.length;
        inFlight++;
        decoder.decode(buffer, { transfer: true }).then((arrays) => {
          values += valueCount(arrays);
          if (release) decoder.release(arrays);
          inFlight--;
          if (next < files.length) submit();
          else if (inFlight === 0) done();
        }, fail);
      }
    };
    submit();
  });
  const row = { ...measured(), values, bytes, segments: files.length };
  decoder.terminate();
  return row;
}

// n workers each decoding every n-th file on its own, started together once all have warmed up.
async function alone(files, n, release, mainThreadPath) {
  const workers = Array.from({ length: n }, (_, i) => new Worker(new URL('./pool-ceiling-worker.mjs', import.meta.url), {
    workerData: { ceiling: true, files: files.filter((_, k) => k % n === i), simd, release, warm: WARM_SEGMENTS, mainThreadPath },
  }));
  const next = (worker) => new Promise((resolve, reject) => {
    worker.once('message', resolve);
    worker.once('error', reject);
  });
  await Promise.all(workers.map(next));
  const measured = startMeasure();
  const totals = await Promise.all(workers.map((worker) => {
    const done = next(worker);
    worker.postMessage('go');
    return done;
  }));
  const row = { ...measured(), segments: files.length };
  await Promise.all(workers.map((worker) => worker.terminate()));
  row.values = totals.reduce((sum, t) => sum + t.values, 0);
  row.bytes = totals.reduce((sum, t) => sum + t.bytes, 0);
  return row;
}

try {
  makeMatch();
  const files = segmentFiles();
  console.log(`match: ${minutes} min, ${files.length} segments of 1 s, 23 rigs; ${cpus().length} cores; ` +
    `${simd ? 'SIMD' : 'scalar'} module; Node ${process.version}`);
  const rows = [];
  for (const release of releaseModes) {
    const how = release ? ', results released' : '';
    // The main thread runs first and last: on a shared machine the better of the two is the base.
    const first = { label: `main thread, createDecoder()${how}`, ...(await mainThread(files, release)) };
    const group = [first];
    for (const n of workerCounts) group.push({ label: `createWorkerDecoder({ workers: ${n} })${how}`, ...(await pool(files, n, undefined, release)) });
    const echoUrl = new URL('./pool-echo-worker.mjs', import.meta.url);
    if (echo && !release) for (const n of workerCounts) group.push({ label: `echo workers: ${n} (no decode)`, echo: true, ...(await pool(files, n, echoUrl, false)) });
    for (const mainThreadPath of ceiling ? [false, true] : []) {
      const way = mainThreadPath ? ' as the main thread does' : '';
      for (const n of workerCounts) {
        group.push({ label: `${n} workers each decoding 1/${n} of the match${way}, no messages${how}`, ...(await alone(files, n, release, mainThreadPath)) });
      }
    }
    const last = { label: `main thread again${how}`, ...(await mainThread(files, release)) };
    group.push(last);
    const base = first.seconds <= last.seconds ? first : last;
    for (const row of group) rows.push({ ...row, base });
  }
  // Wall time depends on how much of the cores the process gets (the machine is shared); CPU
  // time does not: CPU / main shows what the pool adds (copies, messages, idle spinning).
  console.log('\n| decoder | wall s | JSON MB/s | values/s | speed-up vs the faster main-thread run of its kind | CPU s | CPU / main CPU | main thread CPU s | page faults / segment |');
  console.log('|---|---:|---:|---:|---:|---:|---:|---:|---:|');
  for (const r of rows) {
    const { base } = r;
    // An echo worker answers with copies of one segment: its value count is not the match's.
    if (!r.echo && r.values !== base.values) throw new Error(`${r.label} decoded ${r.values} values, the main thread ${base.values}`);
    console.log(`| ${r.label} | ${r.seconds.toFixed(2)} | ${(r.bytes / r.seconds / 1e6).toFixed(1)} | ` +
      `${(r.values / r.seconds).toExponential(3)} | ${(base.seconds / r.seconds).toFixed(2)} | ` +
      `${r.cpu.toFixed(2)} | ${(r.cpu / base.cpu).toFixed(2)} | ${r.mainCpu.toFixed(2)} | ${(r.faults / r.segments).toFixed(1)} |`);
  }
} finally {
  if (!keptDir) rmSync(dir, { recursive: true, force: true });
}
