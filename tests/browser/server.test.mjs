// The rigstream server: MIME types, path traversal, cache headers, CSP, bare import rewriting,
// SSE announcements of a growing live manifest.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import net from 'node:net';
import { tempDir, startServer, writeManifest, root } from './support.mjs';
import { rewriteBareImports, VIEWER_CSP } from '../../web/server/server.mjs';

let data, srv;
before(async () => {
  data = tempDir();
  fs.mkdirSync(path.join(data, 'rec'));
  fs.mkdirSync(path.join(data, 'live'));
  fs.writeFileSync(path.join(data, 'rec', 'seg-0.json'), '{"version":"0.3.0"}');
  fs.writeFileSync(path.join(data, 'rec', 'x.wasm'), Buffer.from([0, 97, 115, 109, 1, 0, 0, 0]));
  writeManifest(path.join(data, 'rec', 'manifest.json'), { version: 1, type: 'recorded', fps: 30, segments: [{ uri: 'seg-0.json', startFrame: 0, endFrame: 29 }], endList: true });
  writeManifest(path.join(data, 'live', 'manifest.json'), { version: 1, type: 'live', fps: 30, segments: [], endList: false });
  fs.writeFileSync(path.join(data, 'live', 'seg-0.json'), '{}');
  fs.writeFileSync(path.join(data, '.hidden.json'), 'secret');
  fs.mkdirSync(path.join(data, 'clips', 'kick'), { recursive: true });
  writeManifest(path.join(data, 'clips', 'kick', 'manifest.json'), { version: 1, segments: [] });
  fs.writeFileSync(path.join(data, 'clips', 'index.json'), JSON.stringify([{ name: 'kick', manifest: 'kick/manifest.json' },
    { name: 'escape', manifest: '../../package.json' }, { name: 'gone', manifest: 'gone/manifest.json' }, 7]));
  srv = await startServer(data);
});
after(() => srv.close());

const get = (p, init) => fetch(srv.base + p, init);

// Raw request line, so "../" reaches the server unnormalised (fetch would normalise it).
function rawGet(target) {
  return new Promise((resolve, reject) => {
    const { port } = srv.server.address();
    const sock = net.connect(port, '127.0.0.1', () => sock.write(`GET ${target} HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n`));
    let out = '';
    sock.on('data', (d) => { out += d; });
    sock.on('end', () => resolve(Number(out.split(' ')[1])));
    sock.on('error', reject);
  });
}

test('viewer page: HTML with the strict CSP and no inline script', async () => {
  const r = await get('/');
  assert.equal(r.status, 200);
  assert.equal(r.headers.get('content-type'), 'text/html; charset=utf-8');
  assert.equal(r.headers.get('content-security-policy'), VIEWER_CSP);
  assert.equal(VIEWER_CSP, "script-src 'self' 'wasm-unsafe-eval'");
  const html = await r.text();
  assert.doesNotMatch(html, /<script(?![^>]*\bsrc=)[^>]*>/);
});

test('MIME types: wasm, json, js, css', async () => {
  assert.equal((await get('/examples/data/rec/x.wasm')).headers.get('content-type'), 'application/wasm');
  assert.equal((await get('/examples/data/rec/seg-0.json')).headers.get('content-type'), 'application/json; charset=utf-8');
  assert.equal((await get('/web/viewer/viewer.js')).headers.get('content-type'), 'text/javascript; charset=utf-8');
  assert.equal((await get('/web/viewer/viewer.css')).headers.get('content-type'), 'text/css; charset=utf-8');
  assert.equal((await get('/node_modules/three/build/three.module.js')).status, 200);
});

test('only the intended folders are served; traversal and dotfiles are refused', async () => {
  for (const p of ['/package.json', '/node_modules/playwright-core/package.json', '/tools/setup.sh', '/web/../package.json',
    '/examples/data/.hidden.json', '/examples/data/rec', '/web/%2e%2e/package.json', '/dist/../../etc/passwd']) {
    assert.equal((await get(p)).status, 404, p);
  }
  for (const p of ['/web/../package.json', '/examples/data/../../package.json', '/web/..%2f..%2fpackage.json', '/examples/data/%2e%2e/%2e%2e/package.json']) {
    assert.equal(await rawGet(p), 404, `raw ${p}`);
  }
  assert.equal(await rawGet('/web/%00'), 400);
  assert.equal(await rawGet('/web/%E0%A4%A'), 400);
  assert.equal((await get('/web/viewer/index.html', { method: 'POST' })).status, 405);
});

test('a symlink out of a served folder is refused', async () => {
  const link = path.join(data, 'rec', 'escape.json');
  fs.symlinkSync(path.join(root, 'package.json'), link);
  assert.equal((await get('/examples/data/rec/escape.json')).status, 404);
});

test('cache headers: immutable live segments, revalidated recordings and manifests, ETag revalidation', async () => {
  assert.equal((await get('/examples/data/rec/seg-0.json')).headers.get('cache-control'), 'public, max-age=60, must-revalidate');
  assert.equal((await get('/examples/data/live/seg-0.json')).headers.get('cache-control'), 'public, max-age=31536000, immutable');
  const m = await get('/examples/data/live/manifest.json');
  assert.equal(m.headers.get('cache-control'), 'public, max-age=1');
  assert.equal((await get('/examples/data/rec/manifest.json')).headers.get('cache-control'), 'no-cache');
  const again = await get('/examples/data/live/manifest.json', { headers: { 'If-None-Match': m.headers.get('etag') } });
  assert.equal(again.status, 304);
  assert.equal((await get('/examples/data/rec/seg-0.json')).headers.get('access-control-allow-origin'), '*');
});

test('a live manifest names the push channel; a recorded one is served as written', async () => {
  const live = await (await get('/examples/data/live/manifest.json')).json();
  assert.equal(live.push, '/events?path=%2Fexamples%2Fdata%2Flive%2Fmanifest.json');
  const rec = await (await get('/examples/data/rec/manifest.json')).json();
  assert.equal(rec.push, undefined);
});

test('bare module specifiers are rewritten to served URLs', async () => {
  const map = new Map([['three', '/node_modules/three/build/three.module.js'], ['rigstream', '/dist/index.js']]);
  const src = `import * as T from 'three';\nimport { a } from "rigstream";\nimport x from './local.js';\nconst m = import('three/addons/controls/OrbitControls.js');\nimport 'rigstream';`;
  assert.equal(rewriteBareImports(src, map),
    `import * as T from '/node_modules/three/build/three.module.js';\nimport { a } from "/dist/index.js";\nimport x from './local.js';\nconst m = import('/node_modules/three/examples/jsm/controls/OrbitControls.js');\nimport '/dist/index.js';`);
  const served = await (await get('/web/viewer/viewer.js')).text();
  assert.match(served, /from '\/node_modules\/three\/build\/three\.module\.js'/);
  assert.doesNotMatch(served, /from 'three'/);
});

test('SSE: an event per change of the live manifest; unknown paths refused', async () => {
  assert.equal((await get('/events?path=/package.json')).status, 404);
  assert.equal((await get('/events?path=/examples/data/../../package.json')).status, 404);
  const controller = new AbortController();
  const r = await get('/events?path=/examples/data/live/manifest.json', { signal: controller.signal });
  assert.equal(r.headers.get('content-type'), 'text/event-stream; charset=utf-8');
  const reader = r.body.getReader();
  await new Promise((resolve) => setTimeout(resolve, 300));
  writeManifest(path.join(data, 'live', 'manifest.json'), { version: 1, type: 'live', fps: 30, segments: [{ uri: 'seg-0.json', startFrame: 0, endFrame: 14 }], endList: false });
  let text = '';
  const deadline = Date.now() + 5000;
  while (!text.includes('event: segment') && Date.now() < deadline) {
    const { value } = await reader.read();
    text += new TextDecoder().decode(value);
  }
  controller.abort();
  assert.match(text, /event: segment\ndata: \{"segments":1,"endFrame":14,"endList":false\}/);
});

test('/sources.json lists the streams that exist, never paths outside the data folder', async () => {
  const r = await get('/sources.json');
  assert.equal(r.headers.get('content-type'), 'application/json; charset=utf-8');
  assert.deepEqual(await r.json(), { sources: [
    { label: 'live game', src: '/examples/data/live/manifest.json' },
    { label: 'clip: kick', src: '/examples/data/clips/kick/manifest.json' }] });
});
