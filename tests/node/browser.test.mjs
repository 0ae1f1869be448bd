// The package in a real browser (Debian's Chromium, headless, through playwright-core): loaded
// from dist/ under a strict CSP (script-src 'self' 'wasm-unsafe-eval'), variant chosen by the
// SIMD probe, module fetched and compiled by the browser, decode on the main thread and in a
// module Worker (createWorkerDecoder), values equal to libzfp's, errors with code and path.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { createServer } from 'node:http';
import { readFileSync, existsSync } from 'node:fs';
import { join } from 'node:path';
import { chromium } from 'playwright-core';
import { ROOT, tempDir, randomSegment } from './helpers.mjs';

const CHROMIUM = '/usr/bin/chromium';
const ARGS = ['--headless', '--no-sandbox', '--disable-gpu', '--disable-background-networking',
  '--disable-component-update', '--disable-sync', '--no-first-run'];
const TYPES = { '.js': 'text/javascript', '.mjs': 'text/javascript', '.wasm': 'application/wasm', '.html': 'text/html', '.json': 'application/json' };

const PAGE_SCRIPT = `
import { createDecoder, createWorkerDecoder, simdSupported } from '/dist/index.js';
const text = await (await fetch('/segment.json')).text();
const out = { simd: simdSupported() };
try {
  const decoder = await createDecoder();
  out.variant = decoder.variant;
  const segment = decoder.decode(new TextEncoder().encode(text));
  out.main = segment.rigs.map((rig) => ({ id: rig.id, loc: Array.from(rig.loc), boneRot: Array.from(rig.boneRot), boneOff: Array.from(rig.boneOff), boneLen: Array.from(rig.boneLen) }));
  segment.free();
  try { decoder.decode('{"version":"0.3.0","header":{"startFrame":0}}'); } catch (e) { out.error = { name: e.name, code: e.code, path: e.path }; }
  const worker = await createWorkerDecoder();
  out.workerVariant = worker.variant;
  const copy = await worker.decode(text);
  out.worker = copy.rigs.map((rig) => ({ id: rig.id, loc: Array.from(rig.loc), boneRot: Array.from(rig.boneRot), boneOff: Array.from(rig.boneOff), boneLen: Array.from(rig.boneLen) }));
  try { await worker.decode('[]'); } catch (e) { out.workerError = { name: e.name, code: e.code, path: e.path }; }
  worker.terminate();
} catch (e) {
  out.failure = String(e && e.stack || e);
}
window.__result = out;
`;

let tmp;
let server;
let origin;
let fixture;
const missing = [];  // paths the page asked for that do not exist

before(async () => {
  tmp = tempDir();
  fixture = randomSegment(4242, tmp.dir, { maxRigs: 3 });
  server = createServer((request, response) => {
    const url = new URL(request.url, 'http://x');
    const headers = { 'Content-Security-Policy': "default-src 'self'; script-src 'self' 'wasm-unsafe-eval'", 'Cache-Control': 'no-store' };
    let body = null;
    let type = 'text/plain';
    if (url.pathname === '/') { body = '<!doctype html><meta charset="utf-8"><script type="module" src="/page.js"></script>'; type = TYPES['.html']; }
    else if (url.pathname === '/page.js') { body = PAGE_SCRIPT; type = TYPES['.js']; }
    else if (url.pathname === '/segment.json') { body = fixture.json; type = TYPES['.json']; }
    else if (/^\/dist\/[\w.-]+$/.test(url.pathname) && existsSync(join(ROOT, url.pathname))) {
      body = readFileSync(join(ROOT, url.pathname));
      type = TYPES[url.pathname.slice(url.pathname.lastIndexOf('.'))] || 'application/octet-stream';
    }
    if (url.pathname === '/favicon.ico') { response.writeHead(204, headers); response.end(); return; }
    if (body === null) { missing.push(url.pathname); response.writeHead(404, headers); response.end(); return; }
    response.writeHead(200, { ...headers, 'Content-Type': type });
    response.end(body);
  });
  await new Promise((resolve) => server.listen(0, '127.0.0.1', resolve));
  origin = `http://127.0.0.1:${server.address().port}`;
});
after(() => {
  server.close();
  tmp.cleanup();
});

test('in Chromium under a strict CSP: main thread and module worker decode to libzfp values', { skip: !existsSync(CHROMIUM) && 'no /usr/bin/chromium (run tools/setup.sh)', timeout: 120000 }, async () => {
  const browser = await chromium.launch({ executablePath: CHROMIUM, args: ARGS });
  try {
    const page = await browser.newPage();
    const problems = [];
    page.on('pageerror', (error) => problems.push(String(error)));
    page.on('console', (message) => { if (message.type() === 'error') problems.push(message.text()); });
    await page.goto(`${origin}/`);
    await page.waitForFunction(() => window.__result !== undefined, null, { timeout: 90000 });
    const result = await page.evaluate(() => window.__result);
    assert.equal(result.failure, undefined, result.failure);
    assert.deepEqual(missing, []);
    assert.deepEqual(problems, []);
    assert.equal(result.variant, result.simd ? 'simd' : 'scalar');
    assert.equal(result.workerVariant, result.variant);
    for (const decoded of [result.main, result.worker]) {
      assert.equal(decoded.length, fixture.expected.rigs.length);
      decoded.forEach((rig, i) => {
        const want = fixture.expected.rigs[i];
        assert.equal(rig.id, want.id);
        for (const field of ['loc', 'boneRot', 'boneOff', 'boneLen']) {
          // Numbers crossed as float32 -> float64 -> JSON -> float64: comparing as float32 is exact.
          assert.deepEqual(Float32Array.from(rig[field]), want[field], `rigs[${i}].${field}`);
        }
      });
    }
    assert.deepEqual(result.error, { name: 'RigDecodeError', code: 'MISSING_KEY', path: 'header.endFrame' });
    assert.equal(result.workerError.name, 'RigDecodeError');
    assert.equal(result.workerError.code, 'WRONG_TYPE');
  } finally {
    await browser.close();
  }
});
