// Benchmark (not a test): bench/pool-decode.mjs's whole match decoded in headless Chromium
// (Debian's, through playwright-core, as the browser tests start it), by one decoder on the
// page's thread and by createWorkerDecoder({ workers: n }) for n = 1, 2, 4: every segment fetched
// from a local rigstream server (not timed: the server on the same two cores would be measured)
// and decoded into SegmentArrays, 300 segments at a time by every decoder in turn. Every decoder
// runs twice, keeping each result until the collector frees it, and handing it back with
// release() once its values are counted (later copies reuse its buffer; --no-release: only the
// first). Each is compared with the page's thread used the same way; the last columns are the
// page thread's own busy time during each decoder's runs (what is left for rendering).
//
// Usage: node bench/pool-decode-browser.mjs --dir DIR [--workers 1,2,4] [--segments N] [--no-release]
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
const releaseModes = args.includes('--no-release') ? [false] : [false, true];
if (!dir || workerCounts.some((n) => !(n >= 1 && n <= 16)) || !(limit >= 1)) {
  console.error('usage: node bench/pool-decode-browser.mjs --dir DIR [--workers 1,2,4] [--segments N] [--no-release]');
  process.exit(2);
}
const names = readdirSync(resolve(dir)).filter((name) => /^seg-\d+\.json$/.test(name)).sort().slice(0, limit);
if (!names.length) throw new Error(`no seg-*.json in ${dir}: make the match with node bench/pool-decode.mjs --dir ${dir}`);

// Runs in the page: fetches the segments a chunk at a time (not timed), then decodes each chunk
// with every decoder in turn (alternated, so a change of the machine's load hits them alike),
// timing the decodes only: the page's thread decodes one after the other, a pool gets at most
// 4 decodes per worker in flight, its inputs transferred (each decoder gets its own copies).
async function decodeAll({ urls, workerCounts, chunk, releaseModes }) {
  const { createDecoder, createWorkerDecoder } = await import('/dist/index.js');
  const decoders = [];
  for (const release of releaseModes) {
    const how = release ? ', results released' : '';
    const page = { label: `page thread, createDecoder()${how}`, workers: 0, release, decoder: await createDecoder() };
    decoders.push(page);
    for (const workers of workerCounts) {
      decoders.push({ label: `createWorkerDecoder({ workers: ${workers} })${how}`, workers, release, decoder: await createWorkerDecoder({ workers }) });
    }
    decoders.push({ ...page, label: `page thread again${how}` });
  }
  const valueCount = (arrays) => arrays.rigs.reduce((sum, rig) =>
    sum + rig.loc.length + rig.boneRot.length + rig.boneOff.length + rig.boneLen.length, 0);
  for (const d of decoders) Object.assign(d, { seconds: 0, values: 0, bytes: 0, busy: 0 });

  async function timed(d, buffers) {
    const t0 = performance.now();
    if (!d.workers) {
      for (const buffer of buffers) {
        const segment = d.decoder.decode(new Uint8Array(buffer));
        const arrays = segment.toArrays();
        d.values += valueCount(arrays);
        segment.free();
        if (d.release) d.decoder.release(arrays);
      }
    } else {
      const inFlight = new Set();
      for (const buffer of buffers) {
        const decoding = d.decoder.decode(buffer, { transfer: true }).then((arrays) => {
          d.values += valueCount(arrays);
          if (d.release) d.decoder.release(arrays);
          inFlight.delete(decoding);
        });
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
      const busy0 = await window.pageThreadBusySeconds();
      await timed(d, copies);
      d.busy += await window.pageThreadBusySeconds() - busy0;
    }
  }
  for (const d of decoders) if (d.workers) d.decoder.terminate(); else d.decoder.destroy();  // destroy() is idempotent
  // The faster of a kind's two page-thread runs is the base of that kind's rows.
  const baseOf = (d) => decoders.filter((e) => !e.workers && e.release === d.release).reduce((a, b) => (b.seconds < a.seconds ? b : a));
  return { rows: decoders.map((d) => ({ label: d.label, seconds: d.seconds, values: d.values, bytes: d.bytes, busy: d.busy, baseSeconds: baseOf(d).seconds, baseValues: baseOf(d).values })),
    cores: navigator.hardwareConcurrency, userAgent: navigator.userAgent };
}

const server = await startServer(resolve(dir));
const browser = await launchBrowser();
try {
  const page = await browser.newPage();
  // The page thread's busy time (Chromium's TaskDuration: every task it ran, the pool's messages
  // and the collector included), read between the timed runs: what a pool leaves to the thread
  // that renders.
  const devtools = await page.context().newCDPSession(page);
  await devtools.send('Performance.enable');
  await page.exposeFunction('pageThreadBusySeconds', async () =>
    (await devtools.send('Performance.getMetrics')).metrics.find((m) => m.name === 'TaskDuration').value);
  page.setDefaultTimeout(600000);
  await page.goto(`${server.base}/sources.json`);
  const urls = names.map((name) => `/examples/data/${name}`);
  await page.evaluate(decodeAll, { urls: urls.slice(0, 60), workerCounts, chunk: 60, releaseModes });  // warm the caches and the engine
  const { rows, cores, userAgent } = await page.evaluate(decodeAll, { urls, workerCounts, chunk: 300, releaseModes });
  console.log(`${names.length} segments of ${dir}; ${userAgent.match(/(?:Headless)?Chrome\/[\d.]+/)?.[0] ?? 'Chromium'}, ${cores} cores`);
  console.log('\n| decoder | decode wall s | JSON MB/s | speed-up vs the faster page-thread run of its kind | page thread busy s | page thread µs / segment |\n|---|---:|---:|---:|---:|---:|');
  for (const r of rows) {
    if (r.values !== r.baseValues) throw new Error(`${r.label} decoded ${r.values} values, the page thread ${r.baseValues}`);
    console.log(`| ${r.label} | ${r.seconds.toFixed(2)} | ${(r.bytes / r.seconds / 1e6).toFixed(1)} | ${(r.baseSeconds / r.seconds).toFixed(2)} | ` +
      `${r.busy.toFixed(2)} | ${(r.busy / names.length * 1e6).toFixed(0)} |`);
  }
} finally {
  await browser.close();
  await server.close();
}
