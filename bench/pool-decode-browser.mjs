// Benchmark (not a test): bench/pool-decode.mjs's whole match decoded in headless Chromium
// (Debian's, through playwright-core, as the browser tests start it), by one decoder on the
// page's thread and by createWorkerDecoder({ workers: n }) for n = 1, 2, 4: every segment fetched
// from a local rigstream server (not timed: the server on the same two cores would be measured)
// and decoded into SegmentArrays, 300 segments at a time by every decoder in turn.
//
// Usage: node bench/pool-decode-browser.mjs --dir DIR [--workers 1,2,4] [--segments N]
//   --dir       a match made by `node bench/pool-decode.mjs --dir DIR` (its seg-*.json files)
//   --segments  only the first N segments (default: all)
import { readdirSync } from 'node:fs';
import { resolve } from 'node:path';
import { launchBrowser, startServer } from '../tests/browser/support.mjs';

const args = process.argv.slice(2);
const option = (name, fallback) => (args.includes(name) ? args[args.indexOf(name) + 1] : fallback);
const dir = option('--dir', null);
const workerCounts = option('--workers', '1,2,4').split(',').map(Number);
const limit = Number(option('--segments', 'Infinity'));
if (!dir || workerCounts.some((n) => !(n >= 1 && n <= 16)) || !(limit >= 1)) {
  console.error('usage: node bench/pool-decode-browser.mjs --dir DIR [--workers 1,2,4] [--segments N]');
  process.exit(2);
}
const names = readdirSync(resolve(dir)).filter((name) => /^seg-\d+\.json$/.test(name)).sort().slice(0, limit);
if (!names.length) throw new Error(`no seg-*.json in ${dir}: make the match with node bench/pool-decode.mjs --dir ${dir}`);

// Runs in the page: fetches the segments a chunk at a time (not timed), then decodes each chunk
// with every decoder in turn (alternated, so a change of the machine's load hits them alike),
// timing the decodes only: the page's thread decodes one after the other, a pool gets at most
// 4 decodes per worker in flight, its inputs transferred (each decoder gets its own copies).
async function decodeAll({ urls, workerCounts, chunk }) {
  const { createDecoder, createWorkerDecoder } = await import('/dist/index.js');
  const decoders = [{ label: 'page thread, createDecoder()', workers: 0, decoder: await createDecoder() }];
  for (const workers of workerCounts) {
    decoders.push({ label: `createWorkerDecoder({ workers: ${workers} })`, workers, decoder: await createWorkerDecoder({ workers }) });
  }
  decoders.push({ label: 'page thread again', workers: 0, decoder: decoders[0].decoder });
  const valueCount = (arrays) => arrays.rigs.reduce((sum, rig) =>
    sum + rig.loc.length + rig.boneRot.length + rig.boneOff.length + rig.boneLen.length, 0);
  for (const d of decoders) Object.assign(d, { seconds: 0, values: 0, bytes: 0 });

  async function timed(d, buffers) {
    const t0 = performance.now();
    if (!d.workers) {
      for (const buffer of buffers) {
        const segment = d.decoder.decode(new Uint8Array(buffer));
        d.values += valueCount(segment.toArrays());
        segment.free();
      }
    } else {
      const inFlight = new Set();
      for (const buffer of buffers) {
        const decoding = d.decoder.decode(buffer, { transfer: true }).then((arrays) => { d.values += valueCount(arrays); inFlight.delete(decoding); });
        inFlight.add(decoding);
        if (inFlight.size >= 4 * d.workers) await Promise.race(inFlight);
      }
      await Promise.all(inFlight);
    }
    d.seconds += (performance.now() - t0) / 1000;
  }

  for (let at = 0; at < urls.length; at += chunk) {
    const buffers = await Promise.all(urls.slice(at, at + chunk).map((url) => fetch(url).then((r) => r.arrayBuffer())));
    for (const d of decoders) {
      const copies = buffers.map((buffer) => buffer.slice(0));
      d.bytes += copies.reduce((sum, b) => sum + b.byteLength, 0);
      await timed(d, copies);
    }
  }
  decoders[0].decoder.destroy();
  for (const d of decoders) if (d.workers) d.decoder.terminate();
  return { rows: decoders.map(({ label, seconds, values, bytes }) => ({ label, seconds, values, bytes })),
    cores: navigator.hardwareConcurrency, userAgent: navigator.userAgent };
}

const server = await startServer(resolve(dir));
const browser = await launchBrowser();
try {
  const page = await browser.newPage();
  page.setDefaultTimeout(600000);
  await page.goto(`${server.base}/sources.json`);
  const urls = names.map((name) => `/examples/data/${name}`);
  await page.evaluate(decodeAll, { urls: urls.slice(0, 60), workerCounts, chunk: 60 });  // warm the caches and the engine
  const { rows, cores, userAgent } = await page.evaluate(decodeAll, { urls, workerCounts, chunk: 300 });
  const base = rows[0].seconds <= rows.at(-1).seconds ? rows[0] : rows.at(-1);
  console.log(`${names.length} segments of ${dir}; ${userAgent.match(/(?:Headless)?Chrome\/[\d.]+/)?.[0] ?? 'Chromium'}, ${cores} cores`);
  console.log('\n| decoder | decode wall s | JSON MB/s | speed-up vs the faster page-thread run |\n|---|---:|---:|---:|');
  for (const r of rows) {
    if (r.values !== base.values) throw new Error(`${r.label} decoded ${r.values} values, the page thread ${base.values}`);
    console.log(`| ${r.label} | ${r.seconds.toFixed(2)} | ${(r.bytes / r.seconds / 1e6).toFixed(1)} | ${(base.seconds / r.seconds).toFixed(2)} |`);
  }
} finally {
  await browser.close();
  await server.close();
}
