// Benchmark (not a test): what a worker pool can get out of the cores before it decodes anything.
// Every "decode" is a fixed amount of arithmetic (about --work µs) done in a worker_threads
// worker; the main thread keeps 4 requests in flight per worker, as bench/pool-decode.mjs does,
// and the wall time is compared with the main thread doing all that arithmetic itself (so 2
// workers on 2 cores would ideally give 2.00x).
// Messages are either tiny ({ id } both ways) or shaped like the pool's (wasm/pool.js,
// wasm/packed.js): a fresh 170 KB input transferred to the worker, as a file read makes one, and
// a reply of that input (sent back, as the pool's worker does; --keep-inputs: dropped in the
// worker instead), a 264 KB buffer (handed back with the next requests, as release() does), a
// table of 394 numbers and two strings. A row with no messages at all (each worker told once to
// do its share, the main thread waiting for all to say they are done) shows what the cores give.
//
// Usage: node bench/worker-messaging.mjs [--work 500] [--messages 5400] [--workers 1,2] [--keep-inputs]
import { Worker, isMainThread, parentPort } from 'node:worker_threads';
import { cpus } from 'node:os';
import { performance } from 'node:perf_hooks';
import { startMeasure } from './process-stats.mjs';

const INPUT_BYTES = 170_000, REPLY_BYTES = 264_000, TABLE_NUMBERS = 3 + 23 * 17, IN_FLIGHT = 4;

// The work: a fixed number of steps of a 32-bit generator (CPU time, not wall time, so a thread
// that is preempted does the same work), `steps` calibrated on the main thread first.
let sink = 1;
function spin(steps) {
  let x = sink;
  for (let i = 0; i < steps; i++) x = (Math.imul(x, 1664525) + 1013904223) | 0;
  sink = x;
}

// Steps that take `microseconds` on this thread (the median of 9 timings of a trial count).
function calibrate(microseconds) {
  const trial = 2_000_000;
  spin(trial);  // compiled before timing
  const times = Array.from({ length: 9 }, () => {
    const t0 = performance.now();
    spin(trial);
    return performance.now() - t0;
  }).sort((a, b) => a - b);
  return Math.round(trial * (microseconds / 1000) / times[4]);
}

if (!isMainThread) {
  const spares = [];
  parentPort.on('message', (message) => {
    if (message.op === 'alone') {
      for (let i = 0; i < message.count; i++) spin(message.work);
      parentPort.postMessage({ done: true });
      return;
    }
    if (message.spares) spares.push(...message.spares);
    spin(message.work);
    if (!message.shaped) {
      parentPort.postMessage({ id: message.id });
      return;
    }
    const buffer = spares.pop() || new ArrayBuffer(REPLY_BYTES);
    const result = { buffer, numbers: new Float64Array(TABLE_NUMBERS), strings: ['0.3.0', 'x'.repeat(23 * 12)], errors: [] };
    if (!message.returnInput) {
      parentPort.postMessage({ id: message.id, ok: true, result }, [buffer]);
      return;
    }
    parentPort.postMessage({ id: message.id, ok: true, result, input: message.input }, [buffer, message.input]);
  });
} else {
  const args = process.argv.slice(2);
  const option = (name, fallback) => (args.includes(name) ? args[args.indexOf(name) + 1] : fallback);
  const work = Number(option('--work', '500'));
  const total = Number(option('--messages', '5400'));
  const workerCounts = option('--workers', '1,2').split(',').map(Number);
  const returnInput = !args.includes('--keep-inputs');
  if (!(work > 0) || !(total > 0) || workerCounts.some((n) => !(n >= 1 && n <= 64))) {
    console.error('usage: node bench/worker-messaging.mjs [--work MICROSECONDS] [--messages N] [--workers 1,2] [--keep-inputs]');
    process.exit(2);
  }

  const startWorkers = async (n) => {
    const workers = Array.from({ length: n }, () => new Worker(new URL(import.meta.url)));
    await Promise.all(workers.map((w) => new Promise((ready) => w.once('online', ready))));
    return workers;
  };

  // Each worker spins total/n * work once: the cores alone.
  async function alone(n) {
    const workers = await startWorkers(n);
    const measure = startMeasure();
    await Promise.all(workers.map((w) => new Promise((done) => {
      w.once('message', done);
      w.postMessage({ op: 'alone', work: steps, count: Math.ceil(total / n) });
    })));
    const row = perRequest(measure(), Math.ceil(total / n) * n);
    await Promise.all(workers.map((w) => w.terminate()));
    return row;
  }

  async function pool(n, shaped) {
    const workers = await startWorkers(n);
    const released = [];
    let sent = 0, answered = 0;
    const measure = startMeasure();
    await new Promise((done) => {
      const send = (w) => {
        const id = sent++;
        if (!shaped) { w.postMessage({ id, work: steps }); return; }
        const input = new ArrayBuffer(INPUT_BYTES);
        const spares = released.splice(0, 2);
        w.postMessage({ id, work: steps, shaped, input, spares, returnInput }, [input, ...spares]);
      };
      for (const w of workers) {
        w.on('message', (reply) => {
          answered++;
          if (reply.result) released.push(reply.result.buffer);
          if (sent < total) send(w);
          else if (answered === total) done();
        });
        for (let k = 0; k < IN_FLIGHT && sent < total; k++) send(w);
      }
    });
    const row = perRequest(measure(), total);
    await Promise.all(workers.map((w) => w.terminate()));
    return row;
  }

  // A measurement (process-stats.mjs) per request, in µs.
  function perRequest({ seconds, cpu, mainCpu }, count) {
    return { seconds, perMessage: seconds / count * 1e6, cpuPerMessage: cpu / count * 1e6, mainPerMessage: mainCpu / count * 1e6 };
  }

  const steps = calibrate(work);
  console.log(`${total} requests of ${work} µs of spinning (${steps} steps); ${cpus().length} cores; Node ${process.version}\n`);
  const mainThread = () => {
    const measure = startMeasure();
    for (let i = 0; i < total; i++) spin(steps);
    return perRequest(measure(), total);
  };
  const rows = [['main thread, no worker', 0, mainThread]];
  for (const n of workerCounts) {
    rows.push([`${n}, no messages (each does its share at once)`, n, () => alone(n)],
      [`${n}, tiny messages`, n, () => pool(n, false)], [`${n}, messages of the pool's shape`, n, () => pool(n, true)]);
  }
  rows.push(['main thread again', 0, mainThread]);
  const results = [];
  for (const [label, , run] of rows) results.push({ label, ...(await run()) });
  const base = Math.min(results[0].seconds, results[results.length - 1].seconds);
  const spinCpu = Math.min(results[0].cpuPerMessage, results[results.length - 1].cpuPerMessage);
  console.log('| workers | wall µs / request | speed-up vs the faster main-thread run | process CPU µs / request | of which more than the main thread\'s | main thread CPU µs / request |');
  console.log('|---|---:|---:|---:|---:|---:|');
  for (const r of results) {
    console.log(`| ${r.label} | ${r.perMessage.toFixed(1)} | ${(base / r.seconds).toFixed(2)} | ${r.cpuPerMessage.toFixed(1)} | ` +
      `${(r.cpuPerMessage - spinCpu).toFixed(1)} | ${r.mainPerMessage.toFixed(1)} |`);
  }
}
