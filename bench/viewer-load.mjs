// Benchmark (not a test): what the viewer costs in a browser. Starts a checkout's own server
// (web/server/main.mjs --no-live on 127.0.0.1) and Debian's headless Chromium (playwright-core,
// a fresh profile, so nothing is cached), then measures
//   1. the bundle: every JS and wasm request the viewer page (/) makes until
//      window.rigstreamViewer.ready resolves (the page and its workers), split into package JS
//      (dist/, web/three/), wasm, three.js and the viewer, with raw and gzip -9 bytes;
//   2. decoding as the viewer does it, in a page of that server: `new RigLoader()` (rigstream/three,
//      its worker) parseAsync of the recorded example's segments one after the other and all at
//      once, and createDecoder() + decode + toArrays() + free() on the page's own thread; wall time
//      of all segments and MB/s of segment JSON, median of 5 rounds after one warm-up round.
// Results and how they were made: bench/README-wasm.md, "The viewer before and after the package
// redesign".
// Prints Markdown tables.
//
// Usage: node bench/viewer-load.mjs [--root DIR] [--port N] [--cli PATH] [--rounds N] [--files] [--json FILE]
//   --root   the checkout to serve (default: this repository); it needs dist/ built (npm run build),
//            node_modules/three and examples/data/recorded/seg-*.json (bash tools/make-examples.sh)
//   --port   the server's port (default 0: any free one)
//   --cli    the rigstream binary handed to the server (default: this repository's build/rigstream;
//            unused with --no-live, but the server wants one)
//   --rounds timed rounds of each decode row (default 5; the median is printed, every round too)
//   --files  also list every JS/wasm file loaded until ready, with its number of requests
//   --json   also write the results as JSON to FILE
// Chromium: /usr/bin/chromium, or RIGSTREAM_CHROMIUM. Everything started here is stopped at the end;
// the whole run is bounded (5 minutes).
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { gzipSync } from 'node:zlib';
import { describeCheckout, startServerProcess, stopOnDeadlineOrSignal } from '../tests/browser/support.mjs';

const here = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..');
const args = process.argv.slice(2);
function option(name, fallback) {
  const i = args.indexOf(name);
  if (i < 0) return fallback;
  if (i + 1 >= args.length) usage(`${name} needs a value`);
  return args[i + 1];
}
function usage(message) {
  process.stderr.write(`viewer-load: ${message}\nusage: node bench/viewer-load.mjs [--root DIR] [--port N] [--cli PATH] [--rounds N] [--files] [--json FILE]\n`);
  process.exit(2);
}
const known = new Set(['--root', '--port', '--cli', '--rounds', '--json', '--files']);
for (let i = 0; i < args.length; i++) {
  if (!known.has(args[i])) usage(`unknown option ${args[i]}`);
  if (args[i] !== '--files') i++;
}
const root = path.resolve(option('--root', here));
const port = Number(option('--port', '0'));
const cli = path.resolve(option('--cli', path.join(here, 'build', 'rigstream')));
const ROUNDS = Number(option('--rounds', '5'));
const jsonOut = option('--json', null);
const listFiles = args.includes('--files');
if (!Number.isInteger(port) || port < 0 || port > 65535) usage('--port must be 0..65535');
if (!Number.isInteger(ROUNDS) || ROUNDS < 1 || ROUNDS > 50) usage('--rounds must be 1..50');

const TOTAL_SECONDS = 300;
const CHROMIUM = process.env.RIGSTREAM_CHROMIUM || '/usr/bin/chromium';
// The browser tests' flags (tests/browser/support.mjs) plus --disable-quic; swiftshader gives the
// viewer a software WebGL under --disable-gpu. The profile is a fresh directory (user data dir).
const CHROMIUM_ARGS = ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
  '--disable-background-networking', '--disable-component-update', '--disable-sync',
  '--use-angle=swiftshader', '--enable-unsafe-swiftshader'];

const segmentDir = path.join(root, 'examples', 'data', 'recorded');
const segmentNames = fs.existsSync(segmentDir)
  ? fs.readdirSync(segmentDir).filter((n) => /^seg-\d+\.json$/.test(n)).sort() : [];
if (!segmentNames.length) {
  process.stderr.write(`viewer-load: no ${segmentDir}/seg-*.json: run bash tools/make-examples.sh\n`);
  process.exit(1);
}
for (const need of [path.join(root, 'web', 'server', 'main.mjs'), path.join(root, 'dist', 'index.js'), cli]) {
  if (!fs.existsSync(need)) { process.stderr.write(`viewer-load: ${need} not found\n`); process.exit(1); }
}
const segmentBytes = segmentNames.reduce((sum, n) => sum + fs.statSync(path.join(segmentDir, n)).size, 0);

// --- what was started, and stopping it
let server = null;
let context = null;
let profile = null;
async function stopAll() {
  if (context) {
    const c = context;
    context = null;
    await Promise.race([c.close().catch(() => {}), new Promise((r) => setTimeout(r, 10000))]);
  }
  if (server) await server.stop();
  server = null;
  if (profile) { fs.rmSync(profile, { recursive: true, force: true }); profile = null; }
}
const deadline = stopOnDeadlineOrSignal('viewer-load', TOTAL_SECONDS, stopAll);

async function startServer() {
  server = await startServerProcess([], { checkout: root, cliPath: cli, port, timeoutMs: 20000 });
  return server.base;
}

function category(pathname) {
  if (/^\/dist\/.*\.wasm$/.test(pathname)) return 'wasm';
  if (/^\/(dist|web\/three)\/.*\.m?js$/.test(pathname)) return 'package JS (dist/, web/three/)';
  if (/^\/node_modules\/three\/.*\.m?js$/.test(pathname)) return 'three.js';
  if (/^\/web\/viewer\/.*\.m?js$/.test(pathname)) return 'viewer';
  return null;
}
const CATEGORIES = ['package JS (dist/, web/three/)', 'wasm', 'three.js', 'viewer'];

// 1. The bundle: requests of the page and its workers from navigation until ready resolves.
async function measureBundle(base) {
  const page = await context.newPage();
  const records = [];
  const pending = new Map();  // Request -> its record
  let ready = false;
  const onRequest = (request) => {
    if (ready) return;
    const url = new URL(request.url());
    if (url.origin !== base) return;
    const record = { path: url.pathname, status: 0, body: Buffer.alloc(0), wireBody: 0 };
    record.done = new Promise((resolve) => { record.resolve = resolve; });
    pending.set(request, record);
    records.push(record);
  };
  const onDone = async (request) => {
    const record = pending.get(request);
    if (!record) return;
    pending.delete(request);
    const response = await request.response().catch(() => null);
    if (response) {
      record.status = response.status();
      record.body = await response.body().catch(() => Buffer.alloc(0));
    }
    const sizes = await request.sizes().catch(() => null);
    record.wireBody = sizes ? sizes.responseBodySize : record.body.length;
    record.resolve();
  };
  context.on('requestfinished', onDone);
  context.on('requestfailed', onDone);
  context.on('request', onRequest);
  const problems = [];
  page.on('pageerror', (e) => problems.push(`pageerror: ${e.message}`));
  page.on('console', (m) => { if (m.type() === 'error') problems.push(`console: ${m.text()}`); });
  const t0 = Date.now();
  await page.goto(`${base}/`);
  await page.waitForFunction(() => window.rigstreamViewer && window.rigstreamViewer.ready, null, { timeout: 60000 });
  await page.evaluate(() => window.rigstreamViewer.ready.then(() => true));
  ready = true;
  const readyMs = Date.now() - t0;
  context.off('request', onRequest);
  await Promise.race([Promise.all(records.map((r) => r.done)), new Promise((r) => setTimeout(r, 20000))]);
  context.off('requestfinished', onDone);
  context.off('requestfailed', onDone);
  await page.close();
  if (problems.length) throw new Error(`the viewer reported problems:\n${problems.join('\n')}`);

  const rows = Object.fromEntries(CATEGORIES.map((c) => [c, { requests: 0, repeats: 0, repeatWire: 0, files: new Map() }]));
  const other = { requests: 0, bytes: 0 };
  for (const r of records) {
    const c = category(r.path);
    if (!c) { other.requests++; other.bytes += r.wireBody; continue; }
    rows[c].requests++;
    // A file fetched again (a worker importing a module the page has: revalidated, as the server
    // sends no-cache and ETags) counts as a request; its bytes count once.
    const file = rows[c].files.get(r.path) ?? { body: null, requests: 0 };
    if (file.requests) { rows[c].repeats++; rows[c].repeatWire += r.wireBody; }
    file.requests++;
    if (!file.body && r.body.length) file.body = r.body;
    rows[c].files.set(r.path, file);
  }
  const result = { readyMs, rows: {}, other, files: [] };
  for (const c of CATEGORIES) {
    let raw = 0, gz = 0;
    for (const [p, { body, requests }] of rows[c].files) {
      const bytes = body ?? Buffer.alloc(0);
      const g = gzipSync(bytes, { level: 9 }).length;
      raw += bytes.length;
      gz += g;
      result.files.push({ category: c, path: p, requests, raw: bytes.length, gzip: g });
    }
    result.rows[c] = { requests: rows[c].requests, files: rows[c].files.size, raw, gzip: gz, repeats: rows[c].repeats, repeatWire: rows[c].repeatWire };
  }
  return result;
}

// 2. Decoding in a page of the server (no viewer running): RigLoader and the page's own thread.
async function measureDecode(base) {
  const page = await context.newPage();
  await page.goto(`${base}/sources.json`);  // an origin to import from, no page script running
  const urls = segmentNames.map((n) => `/examples/data/recorded/${n}`);
  const result = await page.evaluate(async ({ urls, rounds }) => {
    const { RigLoader } = await import('/web/three/index.js');
    const { createDecoder } = await import('/dist/index.js');
    const buffers = await Promise.all(urls.map((u) => fetch(u).then((r) => {
      if (!r.ok) throw new Error(`${u}: HTTP ${r.status}`);
      return r.arrayBuffer();
    })));
    const bytes = buffers.reduce((s, b) => s + b.byteLength, 0);
    const countValues = (seg) => seg.rigs.reduce((s, rig) => s + rig.loc.length + rig.boneRot.length + rig.boneOff.length + rig.boneLen.length, 0);
    const median = (list) => { const s = [...list].sort((a, b) => a - b); return s.length % 2 ? s[(s.length - 1) / 2] : (s[s.length / 2 - 1] + s[s.length / 2]) / 2; };
    const loader = new RigLoader();
    // parseAsync transfers (detaches) a worker's input: every round decodes fresh copies, made
    // before its clock starts.
    async function rigLoaderRound(parallel) {
      const copies = buffers.map((b) => b.slice(0));
      let values = 0;
      const t0 = performance.now();
      if (parallel) {
        for (const seg of await Promise.all(copies.map((c) => loader.parseAsync(c)))) values += countValues(seg);
      } else {
        for (const c of copies) values += countValues(await loader.parseAsync(c));
      }
      return { ms: performance.now() - t0, values };
    }
    const decoder = await createDecoder();
    const views = buffers.map((b) => new Uint8Array(b));
    function mainThreadRound() {
      let values = 0;
      const t0 = performance.now();
      for (const v of views) {
        const segment = decoder.decode(v);
        values += countValues(segment.toArrays());
        segment.free();
      }
      return { ms: performance.now() - t0, values };
    }
    const kinds = {
      'RigLoader parseAsync, sequential': () => rigLoaderRound(false),
      [`RigLoader parseAsync, all ${urls.length} in flight`]: () => rigLoaderRound(true),
      'main thread: createDecoder() + decode + toArrays()': async () => mainThreadRound(),
    };
    const out = {};
    for (const [name, run] of Object.entries(kinds)) {
      const first = await run();  // warm-up: worker start, compilation, JIT
      const times = [];
      for (let i = 0; i < rounds; i++) {
        const r = await run();
        if (r.values !== first.values) throw new Error(`${name}: ${r.values} values decoded, ${first.values} in the warm-up`);
        times.push(r.ms);
      }
      out[name] = { ms: median(times), all: times, values: first.values };
    }
    loader.dispose();
    decoder.destroy();
    return { bytes, kinds: out, userAgent: navigator.userAgent, cores: navigator.hardwareConcurrency };
  }, { urls, rounds: ROUNDS });
  await page.close();
  return result;
}

let exitCode = 0;
try {
  const loadBefore = os.loadavg();
  const base = await startServer();
  const { chromium } = await import('playwright-core');
  if (!fs.existsSync(CHROMIUM)) throw new Error(`${CHROMIUM} not found: install Debian's chromium (tools/setup.sh)`);
  profile = fs.mkdtempSync(path.join(os.tmpdir(), 'rigstream-viewer-load-'));
  context = await chromium.launchPersistentContext(profile, { executablePath: CHROMIUM, args: CHROMIUM_ARGS,
    headless: true, viewport: { width: 960, height: 600 }, timeout: 60000 });
  context.setDefaultTimeout(120000);
  for (const p of context.pages()) await p.close();

  const bundle = await measureBundle(base);
  const decode = await measureDecode(base);
  const loadAfter = os.loadavg();

  const mb = decode.bytes / 1e6;
  const lines = [];
  lines.push(`root: ${root} (${describeCheckout(root)}); ${segmentNames.length} segments, ${decode.bytes} bytes of JSON; ` +
    `${decode.userAgent.match(/(?:Headless)?Chrome\/[\d.]+/)?.[0] ?? 'Chromium'}, ${decode.cores} cores; ` +
    `load average ${loadBefore[0].toFixed(2)} before, ${loadAfter[0].toFixed(2)} after`);
  lines.push('');
  lines.push(`Bundle: JS and wasm requests until window.rigstreamViewer.ready (${bundle.readyMs} ms after navigation)`);
  lines.push('');
  lines.push('| part | requests | files | raw bytes | gzip -9 bytes |');
  lines.push('|---|---:|---:|---:|---:|');
  const total = { requests: 0, files: 0, raw: 0, gzip: 0, repeats: 0, repeatWire: 0 };
  for (const c of CATEGORIES) {
    const r = bundle.rows[c];
    lines.push(`| ${c} | ${r.requests} | ${r.files} | ${r.raw} | ${r.gzip} |`);
    for (const k of Object.keys(total)) total[k] += r[k];
  }
  lines.push(`| **total** | ${total.requests} | ${total.files} | ${total.raw} | ${total.gzip} |`);
  lines.push('');
  lines.push(`Bytes count each file once, as served (bare imports rewritten; the server sends no Content-Encoding). ${total.repeats} of the`);
  lines.push(`requests fetch again a module the page already had (the decoder worker's imports; ${total.repeatWire} body bytes on the wire).`);
  lines.push('');
  lines.push(`Not counted above: ${bundle.other.requests} other requests (page, CSS, sources.json, manifest, segments), ${bundle.other.bytes} bytes.`);
  if (listFiles) {
    lines.push('');
    lines.push('| file | part | requests | raw bytes | gzip -9 bytes |');
    lines.push('|---|---|---:|---:|---:|');
    for (const f of bundle.files) lines.push(`| ${f.path} | ${f.category} | ${f.requests} | ${f.raw} | ${f.gzip} |`);
  }
  lines.push('');
  lines.push(`Decode: ${segmentNames.length} recorded segments (${mb.toFixed(2)} MB of JSON), median of ${ROUNDS} rounds after a warm-up`);
  lines.push('');
  lines.push('| decode | wall ms | MB/s of JSON | rounds ms |');
  lines.push('|---|---:|---:|---|');
  for (const [name, k] of Object.entries(decode.kinds)) {
    lines.push(`| ${name} | ${k.ms.toFixed(1)} | ${(mb / (k.ms / 1000)).toFixed(1)} | ${k.all.map((t) => t.toFixed(0)).join(', ')} |`);
  }
  console.log(lines.join('\n'));
  if (jsonOut) {
    fs.writeFileSync(jsonOut, `${JSON.stringify({ root, checkout: describeCheckout(root), loadBefore, loadAfter,
      bundle: { readyMs: bundle.readyMs, rows: bundle.rows, other: bundle.other, files: bundle.files },
      decode: { bytes: decode.bytes, segments: segmentNames.length, userAgent: decode.userAgent, kinds: decode.kinds } }, null, 2)}\n`);
  }
  if (decode.bytes !== segmentBytes) throw new Error(`the page fetched ${decode.bytes} bytes of segments, the files hold ${segmentBytes}`);
} catch (err) {
  process.stderr.write(`viewer-load: ${err.stack || err}\n`);
  exitCode = 1;
} finally {
  await stopAll();
  clearTimeout(deadline);
}
process.exit(exitCode);
