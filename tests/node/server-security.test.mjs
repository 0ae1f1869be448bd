// The `npm start` server against hostile requests (SECURITY.md): path traversal with `..`,
// percent-encoded dots and slashes, absolute paths and request targets, symlinks leading out
// of a served folder, dotfiles, folders that are not meant to be served, oversized requests
// and unknown methods. Requests are written to a raw socket so no client normalises them first.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import net from 'node:net';
import fs from 'node:fs';
import path from 'node:path';
import { createRigServer } from '../../web/server/server.mjs';
import { ROOT, tempDir } from './helpers.mjs';

let server;
let port;
let tmp;
const SECRET = 'top secret outside the data folder\n';

before(async () => {
  tmp = tempDir();
  const data = path.join(tmp.dir, 'data');
  const outside = path.join(tmp.dir, 'outside');
  fs.mkdirSync(path.join(data, 'clips'), { recursive: true });
  fs.mkdirSync(outside);
  fs.writeFileSync(path.join(outside, 'secret.json'), SECRET);
  fs.writeFileSync(path.join(data, 'clips', 'seg.json'), '{"version":"0.3.0"}');
  fs.writeFileSync(path.join(data, '.hidden.json'), SECRET);
  fs.symlinkSync(path.join(outside, 'secret.json'), path.join(data, 'escape.json'));
  fs.symlinkSync(outside, path.join(data, 'escape-dir'));
  fs.symlinkSync('/', path.join(data, 'rootfs'));
  fs.symlinkSync(path.join(data, 'clips', 'seg.json'), path.join(data, 'inside.json'));
  server = createRigServer({ root: ROOT, dataDir: data });
  await new Promise((resolve) => server.listen(0, '127.0.0.1', resolve));
  port = server.address().port;
});

after(async () => {
  await new Promise((resolve) => server.close(resolve));
  tmp.cleanup();
});

// Sends `head` (request line and headers, CRLF-terminated by us) and optional body bytes on a
// fresh connection; resolves with the status code, headers and body the server sent back.
function raw(head, body = null) {
  return new Promise((resolve, reject) => {
    const socket = net.connect(port, '127.0.0.1');
    const chunks = [];
    socket.on('data', (c) => chunks.push(c));
    socket.on('error', (err) => (chunks.length ? finish() : reject(err)));
    socket.on('close', finish);
    socket.setTimeout(10000, () => socket.destroy(new Error(`no answer to ${head.slice(0, 60)}`)));
    function finish() {
      const text = Buffer.concat(chunks).toString('latin1');
      const [headerText, ...rest] = text.split('\r\n\r\n');
      const lines = headerText.split('\r\n');
      const status = Number((/^HTTP\/1\.1 (\d{3})/.exec(lines[0]) || [])[1]);
      const headers = {};
      for (const line of lines.slice(1)) {
        const at = line.indexOf(':');
        if (at > 0) headers[line.slice(0, at).toLowerCase()] = line.slice(at + 1).trim();
      }
      resolve({ status, headers, body: rest.join('\r\n\r\n') });
    }
    socket.write(`${head}\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n`);
    if (body) socket.write(body);
  });
}

const get = (target, method = 'GET') => raw(`${method} ${target} HTTP/1.1`);

test('the intended folders are served', async () => {
  const page = await get('/');
  assert.equal(page.status, 200);
  assert.match(page.headers['content-security-policy'], /script-src 'self' 'wasm-unsafe-eval'/);
  for (const target of ['/dist/index.js', '/web/viewer/viewer.js', '/node_modules/three/build/three.module.js',
    '/examples/data/clips/seg.json', '/examples/data/inside.json']) {
    assert.equal((await get(target)).status, 200, target);
  }
  const wasm = await get('/dist/rigstream-scalar.wasm', 'HEAD');
  assert.equal(wasm.status, 200);
  assert.equal(wasm.headers['content-type'], 'application/wasm');
});

test('path traversal with .., encoded dots and encoded slashes never leaves a served folder', async () => {
  const targets = [
    '/web/../package.json', '/examples/data/../../package.json', '/dist/../../../../etc/passwd',
    '/examples/data/%2e%2e/%2e%2e/package.json', '/examples/data/%2E%2E/outside/secret.json',
    '/examples/data/..%2f..%2fpackage.json', '/examples/data/%2e%2e%2f%2e%2e%2fpackage.json',
    '/examples/data/%252e%252e/%252e%252e/package.json', '/node_modules/three/../../package.json',
    '/node_modules/three/..%2f..%2fpackage.json', '/examples/data/..%5c..%5cpackage.json',
    '/examples/data/clips/..%00/seg.json', '/examples/data/.%2e/outside/secret.json',
  ];
  for (const target of targets) {
    const res = await get(target);
    assert.ok(res.status === 404 || res.status === 400, `${target}: ${res.status}`);
    assert.ok(!res.body.includes('"name": "rigstream"') && !res.body.includes('root:') && !res.body.includes(SECRET),
      `${target} leaked a file`);
  }
});

test('absolute paths and absolute-form request targets are not file system paths', async () => {
  for (const target of ['/etc/passwd', '//etc/passwd', '/examples/data//etc/passwd', '/examples/data/%2fetc%2fpasswd',
    'http://127.0.0.1/etc/passwd', `file://${ROOT}/package.json`, '/examples/data/C:%5cWindows', '*']) {
    const res = await get(target);
    assert.ok([400, 404].includes(res.status), `${target}: ${res.status}`);
    assert.ok(!res.body.includes('root:'), `${target} leaked /etc/passwd`);
  }
});

test('symlinks leading out of the data folder are not followed', async () => {
  for (const target of ['/examples/data/escape.json', '/examples/data/escape-dir/secret.json',
    '/examples/data/rootfs/etc/passwd', `/examples/data/rootfs${ROOT}/package.json`]) {
    const res = await get(target);
    assert.equal(res.status, 404, target);
    assert.ok(!res.body.includes(SECRET) && !res.body.includes('root:'), `${target} leaked`);
  }
});

test('only the intended folders: sources, builds, tools, dotfiles and the repository root are not served', async () => {
  for (const target of ['/package.json', '/CMakeLists.txt', '/tools/setup.sh', '/src/segment/segment.cpp',
    '/include/rigstream/segment.h', '/.git/config', '/build/rigstream', '/third_party/simdjson/simdjson.cpp',
    '/node_modules/typescript/package.json', '/node_modules/.package-lock.json', '/examples/data/.hidden.json',
    '/web/.eslintrc', '/fuzz/corpus/segment/seg-accuracy.json', '/native_tests/main.cpp', '/examples/',
    '/examples/data/', '/examples/data/clips', '/dist/']) {
    const res = await get(target);
    assert.equal(res.status, 404, target);
  }
});

test('unknown and unsafe methods are 405 with Allow: GET, HEAD, OPTIONS', async () => {
  for (const method of ['POST', 'PUT', 'DELETE', 'PATCH', 'TRACE', 'PROPFIND', 'MKCOL']) {
    const res = await get('/examples/data/clips/seg.json', method);
    assert.equal(res.status, 405, method);
    assert.equal(res.headers.allow, 'GET, HEAD, OPTIONS', method);
  }
  assert.equal((await get('/examples/data/clips/seg.json', 'OPTIONS')).status, 204, 'OPTIONS (CORS preflight)');
  // A method HTTP does not define never reaches the handler: node's parser answers 400.
  assert.equal((await get('/examples/data/clips/seg.json', 'FOO')).status, 400);
  const put = await raw('PUT /examples/data/clips/new.json HTTP/1.1\r\nContent-Length: 5', 'hello');
  assert.equal(put.status, 405);
  assert.equal(fs.existsSync(path.join(tmp.dir, 'data', 'clips', 'new.json')), false);
  // CONNECT is answered by node:http itself without a handler: the connection is refused.
  const connect = await get('127.0.0.1:22', 'CONNECT');
  assert.ok(Number.isNaN(connect.status) || connect.status >= 400, `CONNECT: ${connect.status}`);
});

test('oversized requests are rejected and the server keeps serving', async () => {
  const longUrl = await get(`/examples/data/${'a'.repeat(100000)}.json`);
  assert.equal(longUrl.status, 431);
  const bigHeader = await raw(`GET / HTTP/1.1\r\nX-Big: ${'b'.repeat(64 * 1024)}`);
  assert.equal(bigHeader.status, 431);
  const manyHeaders = await raw(`GET / HTTP/1.1\r\n${Array.from({ length: 3000 }, (_, i) => `X-H${i}: v`).join('\r\n')}`);
  assert.equal(manyHeaders.status, 431);
  const bigBody = await raw('POST / HTTP/1.1\r\nContent-Length: 8388608', Buffer.alloc(1 << 20, 0x41));
  assert.equal(bigBody.status, 405);
  const garbage = await raw('\u0001\u0002 not http at all');
  assert.ok(Number.isNaN(garbage.status) || garbage.status === 400, `garbage: ${garbage.status}`);
  assert.equal((await get('/examples/data/clips/seg.json')).status, 200);
});

test('event streams accept only manifests inside the data folder', async () => {
  for (const p of ['/examples/data/../../package.json', '/etc/passwd', '/examples/data/../x/manifest.json',
    '/examples/manifest.json', '/web/manifest.json',
    '/examples/data/.hidden/manifest.json', '/examples/data/clips/seg.json']) {
    const res = await get(`/events?path=${encodeURIComponent(p)}`);
    assert.equal(res.status, 404, p);
  }
});
