// Faults of the `npm start` server found under load and from other origins (SECURITY.md, fault
// table): aborted downloads leaking file descriptors, errors and preflights without CORS, event
// streams that followed links out of the data root, watched manifests that do not exist or let
// one client hold every slot, and the HTTP details a cache in front relies on (If-None-Match per
// RFC 9110, byte ranges, cache lifetimes). The server runs in this process.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import http from 'node:http';
import net from 'node:net';
import fs from 'node:fs';
import path from 'node:path';
import { createRigServer } from '../../web/server/server.mjs';
import { ROOT, tempDir } from './helpers.mjs';

const BIG_BYTES = 24 * 1024 * 1024;   // far more than the socket buffers hold: the server must stop mid-file
const SMALL = Buffer.from('0123456789abcdefghijklmnopqrstuvwxyz');
let tmp, data, server, port;

before(async () => {
  tmp = tempDir();
  data = path.join(tmp.dir, 'data');
  const outside = path.join(tmp.dir, 'outside');
  fs.mkdirSync(path.join(data, 'rec'), { recursive: true });
  fs.mkdirSync(path.join(data, 'live', 'run-a'), { recursive: true });
  fs.mkdirSync(path.join(outside, 'game'), { recursive: true });
  fs.writeFileSync(path.join(data, 'rec', 'big.json'), Buffer.alloc(BIG_BYTES, 0x20));
  fs.writeFileSync(path.join(data, 'rec', 'small.json'), SMALL);
  fs.writeFileSync(path.join(data, 'rec', 'manifest.json'), JSON.stringify({ version: 1, type: 'recorded', segments: [] }));
  fs.writeFileSync(path.join(data, 'live', 'run-a', 'seg-00000.json'), SMALL);
  fs.writeFileSync(path.join(data, 'live', 'manifest.json'), JSON.stringify({ version: 1, type: 'live', endList: false,
    segments: [{ uri: 'run-a/seg-00000.json', startFrame: 0, endFrame: 0 }] }));
  fs.writeFileSync(path.join(data, 'live', 'ended.manifest.json'), JSON.stringify({ version: 1, type: 'live', endList: true, segments: [] }));
  fs.writeFileSync(path.join(outside, 'game', 'manifest.json'), JSON.stringify({ version: 1, type: 'live', segments: [] }));
  fs.symlinkSync(path.join(outside, 'game'), path.join(data, 'escape'));
  server = createRigServer({ root: ROOT, dataDir: data, folder: { dir: path.join(tmp.dir, 'producer'), ready: async () => false } });
  fs.mkdirSync(path.join(tmp.dir, 'producer'));
  await new Promise((resolve) => server.listen(0, '127.0.0.1', resolve));
  port = server.address().port;
});

after(async () => {
  await new Promise((resolve) => server.close(resolve));
  tmp.cleanup();
});

// One request on its own connection; resolves {status, headers, body (Buffer)}.
function request(target, { method = 'GET', headers = {}, localAddress } = {}) {
  return new Promise((resolve, reject) => {
    const req = http.request({ host: '127.0.0.1', port, path: target, method, headers, agent: false, localAddress }, (res) => {
      const chunks = [];
      res.on('data', (c) => chunks.push(c));
      res.on('end', () => resolve({ status: res.statusCode, headers: res.headers, body: Buffer.concat(chunks) }));
    });
    req.setTimeout(10000, () => req.destroy(new Error(`no complete answer to ${method} ${target}`)));
    req.on('error', reject);
    req.end();
  });
}

// An event stream held open: resolves {status, headers, close()} once the headers arrived.
function openStream(manifestPath, localAddress = '127.0.0.1') {
  return new Promise((resolve, reject) => {
    const req = http.request({ host: '127.0.0.1', port, path: `/events?path=${encodeURIComponent(manifestPath)}`, agent: false, localAddress }, (res) => {
      res.resume();
      resolve({ status: res.statusCode, headers: res.headers, close: () => req.destroy() });
    });
    req.setTimeout(20000, () => req.destroy(new Error(`no answer for ${manifestPath}`)));
    req.on('error', reject);
    req.end();
  });
}

const openFds = () => fs.readdirSync('/proc/self/fd').length;

async function until(fn, ms, what) {
  const t0 = Date.now();
  while (!fn()) {
    if (Date.now() - t0 > ms) throw new Error(`timed out waiting for ${what}`);
    await new Promise((resolve) => setTimeout(resolve, 50));
  }
}

// A client that reads the first chunk of a big download, then goes away.
function abortedDownload(target) {
  return new Promise((resolve, reject) => {
    const socket = net.connect(port, '127.0.0.1', () => socket.write(`GET ${target} HTTP/1.1\r\nHost: x\r\n\r\n`));
    socket.once('data', () => { socket.destroy(); resolve(); });
    socket.on('error', reject);
  });
}

test('fault: aborted downloads leave no file open, and the server keeps serving', async () => {
  await abortedDownload('/examples/data/rec/big.json');   // warm up (lazy modules, first allocations)
  await new Promise((resolve) => setTimeout(resolve, 200));
  const before = openFds();
  for (let i = 0; i < 40; i++) await abortedDownload('/examples/data/rec/big.json');
  // Closing happens asynchronously after the socket goes; a leak never goes back down.
  await until(() => openFds() <= before, 10000, `open files back to ${before} (now ${openFds()})`).catch(() => {});
  assert.ok(openFds() <= before, `open files: ${openFds()} after 40 aborted downloads, ${before} before`);
  const small = await request('/examples/data/rec/small.json');
  assert.equal(small.status, 200);
  assert.deepEqual(small.body, SMALL);
});

test('fault: errors carry CORS (404, 405, 400, 416, 503) and are never cached', async () => {
  const cases = [
    ['/examples/data/rec/not-uploaded-yet.json', 'GET', {}, 404],
    ['/examples/data/rec/small.json', 'POST', {}, 405],
    ['/examples/data/%E0%A4%A', 'GET', {}, 400],
    ['/examples/data/rec/small.json', 'GET', { range: 'bytes=1000-' }, 416],
    ['/dir/manifest.json', 'GET', {}, 503],
  ];
  for (const [target, method, headers, status] of cases) {
    const res = await request(target, { method, headers });
    assert.equal(res.status, status, `${method} ${target}`);
    assert.equal(res.headers['access-control-allow-origin'], '*', `${method} ${target}: ${status} without CORS`);
    assert.equal(res.headers['cache-control'], 'no-store', `${method} ${target}`);
  }
  assert.equal((await request('/dir/manifest.json')).headers['retry-after'], '1');
  assert.equal((await request('/examples/data/rec/small.json', { method: 'POST' })).headers.allow, 'GET, HEAD, OPTIONS');
});

test('fault: a CORS preflight is answered (204) for data, the package and events', async () => {
  const preflight = { origin: 'https://player.example', 'access-control-request-method': 'GET',
    'access-control-request-headers': 'if-none-match, range' };
  for (const target of ['/examples/data/rec/small.json', '/examples/data/live/manifest.json', '/dist/index.js', '/events?path=x']) {
    const res = await request(target, { method: 'OPTIONS', headers: preflight });
    assert.equal(res.status, 204, target);
    assert.equal(res.headers['access-control-allow-origin'], '*', target);
    assert.equal(res.headers['access-control-allow-methods'], 'GET, HEAD, OPTIONS', target);
    for (const h of ['if-none-match', 'if-modified-since', 'range', 'if-range']) {
      assert.ok(res.headers['access-control-allow-headers'].toLowerCase().split(/,\s*/).includes(h), `${target}: ${h}`);
    }
    assert.ok(Number(res.headers['access-control-max-age']) > 0, target);
  }
  // The viewer's own files are same-origin only: OPTIONS is answered, but without CORS.
  const app = await request('/web/viewer/viewer.js', { method: 'OPTIONS', headers: preflight });
  assert.equal(app.status, 204);
  assert.equal(app.headers['access-control-allow-origin'], undefined);
  // ETag and Content-Range are readable by a cross-origin player.
  const seg = await request('/examples/data/rec/small.json');
  for (const h of ['etag', 'content-range', 'accept-ranges']) {
    assert.ok(seg.headers['access-control-expose-headers'].toLowerCase().includes(h), h);
  }
});

test('fault: event streams do not follow links out of the data root', async () => {
  const res = await request('/events?path=/examples/data/escape/manifest.json');
  assert.equal(res.status, 404);
  assert.doesNotMatch(res.headers['content-type'], /event-stream/);
  assert.equal(server.events.pollerCount, 0);
});

test('fault: event streams of manifests that do not exist are 404 and start no poller', async () => {
  const answers = await Promise.all(Array.from({ length: 20 }, (_, i) => request(`/events?path=/examples/data/nothing-${i}/manifest.json`)));
  assert.deepEqual(answers.map((r) => r.status), Array(20).fill(404));
  assert.equal((await request('/events?path=/examples/data/rec')).status, 404);
  assert.equal(server.events.pollerCount, 0);
});

test('fault: one client address holds at most 8 event streams (429, Retry-After); pollers are shared and stopped', async () => {
  const mine = [];
  for (let i = 0; i < 8; i++) mine.push(await openStream('/examples/data/live/manifest.json'));
  assert.deepEqual(mine.map((s) => s.status), Array(8).fill(200));
  const ninth = await openStream('/examples/data/live/manifest.json');
  assert.equal(ninth.status, 429);
  assert.ok(Number(ninth.headers['retry-after']) > 0);
  assert.equal(ninth.headers['access-control-allow-origin'], '*');
  const other = await openStream('/examples/data/live/manifest.json', '127.0.0.2');
  assert.equal(other.status, 200, 'another client still gets a stream');
  assert.equal(server.events.pollerCount, 1, 'one poller for one manifest');
  for (const s of [...mine, other]) s.close();
  await until(() => server.events.pollerCount === 0, 10000, 'the poller to stop with its last subscriber');
  const again = await openStream('/examples/data/live/manifest.json');
  assert.equal(again.status, 200, 'slots are given back');
  again.close();
  await until(() => server.events.pollerCount === 0, 10000, 'the poller to stop');
});

test('hardening: at most 200 event streams in all (503 with Retry-After beyond), then served again', async () => {
  const streams = [];
  for (let host = 1; host <= 26; host++) {
    for (let i = 0; i < 8; i++) streams.push(await openStream('/examples/data/live/manifest.json', `127.0.0.${host + 10}`));
  }
  const statuses = streams.map((s) => s.status);
  assert.equal(statuses.filter((s) => s === 200).length, 200);
  assert.equal(statuses.filter((s) => s === 503).length, 8);
  assert.ok(streams.filter((s) => s.status === 503).every((s) => Number(s.headers['retry-after']) > 0));
  for (const s of streams) s.close();
  await until(() => server.events.pollerCount === 0, 10000, 'every stream to close');
  assert.equal((await request('/examples/data/rec/small.json')).status, 200);
});

test('fault: If-None-Match follows RFC 9110 (weak comparison, lists, *) for files and manifests', async () => {
  for (const target of ['/examples/data/rec/small.json', '/examples/data/rec/manifest.json']) {
    const first = await request(target);
    const etag = first.headers.etag;
    assert.match(etag, /^"[^"]+"$/);
    for (const value of [etag, `W/${etag}`, `"nope", ${etag}`, `"a",W/${etag} , "b"`, '*']) {
      const res = await request(target, { headers: { 'if-none-match': value } });
      assert.equal(res.status, 304, `${target} If-None-Match: ${value}`);
      assert.equal(res.headers.etag, etag);
      assert.equal(res.body.length, 0);
    }
    for (const value of ['"nope"', `${etag.slice(0, -1)}x"`, 'garbage', `"nope", W/"other"`]) {
      assert.equal((await request(target, { headers: { 'if-none-match': value } })).status, 200, `${target} If-None-Match: ${value}`);
    }
  }
});

test('fault: a single byte range is served (206, Content-Range), unsatisfiable ones are 416', async () => {
  const target = '/examples/data/rec/small.json';
  const size = SMALL.length;
  const whole = await request(target);
  assert.equal(whole.headers['accept-ranges'], 'bytes');
  const cases = [['bytes=0-9', 0, 9], ['bytes=10-', 10, size - 1], ['bytes=-5', size - 5, size - 1], ['bytes=30-1000', 30, size - 1]];
  for (const [range, start, end] of cases) {
    const res = await request(target, { headers: { range } });
    assert.equal(res.status, 206, range);
    assert.equal(res.headers['content-range'], `bytes ${start}-${end}/${size}`, range);
    assert.deepEqual(res.body, SMALL.subarray(start, end + 1), range);
  }
  for (const range of [`bytes=${size}-`, 'bytes=-0']) {
    const res = await request(target, { headers: { range } });
    assert.equal(res.status, 416, range);
    assert.equal(res.headers['content-range'], `bytes */${size}`);
  }
  // Several ranges, other units, malformed values and a stale If-Range: the whole file.
  for (const headers of [{ range: 'bytes=0-1,5-6' }, { range: 'items=0-1' }, { range: 'bytes=9-2' },
    { range: 'bytes=0-3', 'if-range': '"stale"' }, { range: 'bytes=0-3', 'if-range': `W/${whole.headers.etag}` }]) {
    const res = await request(target, { headers });
    assert.equal(res.status, 200, JSON.stringify(headers));
    assert.deepEqual(res.body, SMALL);
  }
  const current = await request(target, { headers: { range: 'bytes=0-3', 'if-range': whole.headers.etag } });
  assert.equal(current.status, 206);
  const big = await request('/examples/data/rec/big.json', { headers: { range: `bytes=${BIG_BYTES - 3}-` } });
  assert.equal(big.status, 206);
  assert.equal(big.body.length, 3);
});

test('fault: recorded segments revalidate; only live segments are immutable; live manifests live one second', async () => {
  const recorded = (await request('/examples/data/rec/small.json')).headers['cache-control'];
  assert.doesNotMatch(recorded, /immutable/);
  const maxAge = Number((/max-age=(\d+)/.exec(recorded) || [0, 0])[1]);
  assert.ok(/no-cache/.test(recorded) || (maxAge <= 60 && /must-revalidate/.test(recorded)), `recorded segment: ${recorded}`);
  assert.equal((await request('/examples/data/live/run-a/seg-00000.json')).headers['cache-control'], 'public, max-age=31536000, immutable');
  assert.equal((await request('/examples/data/live/manifest.json')).headers['cache-control'], 'public, max-age=1');
  assert.equal((await request('/examples/data/live/ended.manifest.json')).headers['cache-control'], 'no-cache');
  assert.equal((await request('/examples/data/rec/manifest.json')).headers['cache-control'], 'no-cache');
});

test('hardening: clients that trickle their headers (slowloris) are cut off; the server keeps serving', async () => {
  const slow = createRigServer({ root: ROOT, dataDir: data, headersTimeoutMs: 1000 });
  await new Promise((resolve) => slow.listen(0, '127.0.0.1', resolve));
  try {
    const trickle = () => new Promise((resolve, reject) => {
      const socket = net.connect(slow.address().port, '127.0.0.1', () => socket.write('GET /examples/data/rec/small.json HTTP/1.1\r\nHost: x\r\n'));
      let answer = '';
      const timer = setInterval(() => socket.write('X-Slow: 1\r\n'), 200);
      socket.on('data', (c) => { answer += c; });
      socket.on('error', () => {});
      socket.on('close', () => { clearInterval(timer); resolve(answer); });
      setTimeout(() => { clearInterval(timer); socket.destroy(); reject(new Error('a trickling client was never cut off')); }, 15000);
    });
    const answers = await Promise.all(Array.from({ length: 20 }, trickle));
    for (const answer of answers) assert.match(answer, /^(HTTP\/1\.1 408|$)/);
    const ok = await new Promise((resolve, reject) => {
      http.get({ host: '127.0.0.1', port: slow.address().port, path: '/examples/data/rec/small.json', agent: false }, (res) => { res.resume(); resolve(res.statusCode); }).on('error', reject);
    });
    assert.equal(ok, 200);
  } finally {
    await new Promise((resolve) => slow.close(resolve));
  }
});
