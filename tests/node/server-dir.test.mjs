// The server's folder routes (web/server/folder.mjs, docs/manifest.md "Producers that write a
// folder"): a folder URL under the data root answers a recorded manifest made by the native
// `rigstream manifest` (complete files only, ordered by startFrame, the folder left untouched),
// never for a folder outside the data root however the path is spelt, bounded in files and time
// (thousands of tiny files, a CLI that hangs); the --dir folder serves only what its watcher's
// manifest lists; LiveFolder restarts a dying watcher and ends a quiet folder's stream.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import http from 'node:http';
import fs from 'node:fs';
import { spawn, spawnSync } from 'node:child_process';
import path from 'node:path';
import { createRigServer } from '../../web/server/server.mjs';
import { LiveFolder } from '../../web/server/folder.mjs';
import { ROOT, tempDir, cliPath, runCli } from './helpers.mjs';

const MAIN = path.join(ROOT, 'web', 'server', 'main.mjs');
let tmp, data, outside, producer, cli, tiny, port;
let producerReady = true;     // what the --dir folder's ready() answers
const servers = [];

// One tiny segment (a ball, one frame) at `frame`: the header's range is all that changes.
function tinySegment(frame) {
  return tiny.replace('"startFrame":0,"endFrame":0', `"startFrame":${frame},"endFrame":${frame}`);
}

function writeSegments(dir, frames, name = (f) => `seg_${f}.json`) {
  fs.mkdirSync(dir, { recursive: true });
  for (const f of frames) fs.writeFileSync(path.join(dir, name(f)), tinySegment(f));
}

before(async () => {
  cli = cliPath();
  if (runCli(['manifest', '--help']).status !== 0) throw new Error(`${cli} has no \`rigstream manifest\` command: rebuild it (tools/native-build.sh build)`);
  tmp = tempDir();
  data = path.join(tmp.dir, 'data');
  outside = path.join(tmp.dir, 'outside');
  producer = path.join(tmp.dir, 'producer');
  const raw = path.join(tmp.dir, 'tiny.raw.json');
  fs.writeFileSync(raw, JSON.stringify({ version: '0.3.0', startFrame: 0, endFrame: 0, fps: 30, rigs: [{ id: 'ball', type: 'ball', name: 'ball',
    startFrame: 0, endFrame: 0, numRot: 1, numOff: 0, numLen: 0, loc: [1, 2, 3], boneRot: [0, 0, 0, 1], boneOff: [], boneLen: [] }] }));
  const enc = runCli(['encode', raw, '-o', path.join(tmp.dir, 'tiny.json')]);
  assert.equal(enc.status, 0, enc.stderr);
  tiny = fs.readFileSync(path.join(tmp.dir, 'tiny.json'), 'utf8');
  assert.ok(tiny.includes('"startFrame":0,"endFrame":0'), 'encode writes the header range as expected');

  writeSegments(path.join(data, 'sub'), [0, 30, 60, 90, 120]);                 // lexical order is not frame order
  fs.writeFileSync(path.join(data, 'sub', 'half.json'), tinySegment(150).slice(0, 100));
  fs.writeFileSync(path.join(data, 'sub', '.hidden.json'), tinySegment(180));
  fs.writeFileSync(path.join(data, 'sub', 'notes.txt'), 'not a segment');
  writeSegments(outside, [5, 6]);
  fs.symlinkSync(path.join(outside, 'seg_5.json'), path.join(data, 'sub', 'link-out.json'));
  fs.symlinkSync(path.join(data, 'sub', 'seg_0.json'), path.join(data, 'sub', 'link-in.json'));
  fs.symlinkSync(outside, path.join(data, 'escape-dir'));
  writeSegments(path.join(data, '.dot'), [0]);
  writeSegments(path.join(data, 'with'), [0]);
  fs.writeFileSync(path.join(data, 'with', 'manifest.json'), JSON.stringify({ version: 1, type: 'recorded', segments: [{ uri: 'seg_0.json', startFrame: 0, endFrame: 0 }] }));
  writeSegments(path.join(data, 'many'), Array.from({ length: 3000 }, (_, i) => i));

  // The --dir folder as its watcher left it: two files listed, a third still being written.
  writeSegments(producer, [0, 1, 2]);
  fs.writeFileSync(path.join(producer, 'seg_2.json'), tinySegment(2).slice(0, 60));
  fs.writeFileSync(path.join(producer, 'manifest.json'), JSON.stringify({ version: 1, type: 'live', endList: false,
    segments: [{ uri: 'seg_0.json', startFrame: 0, endFrame: 0 }, { uri: 'seg_1.json', startFrame: 1, endFrame: 1 }] }));
  port = await serve({ folder: { dir: producer, ready: async () => producerReady } });
});

after(async () => {
  await Promise.all(servers.map((s) => new Promise((resolve) => s.close(resolve))));
  tmp?.cleanup();
});

async function serve(options = {}) {
  const server = createRigServer({ root: ROOT, dataDir: data, cli, ...options });
  await new Promise((resolve) => server.listen(0, '127.0.0.1', resolve));
  servers.push(server);
  return server.address().port;
}

// GET with the path sent exactly as given (no client-side normalisation of .. or %2e).
function get(port, target, headers = {}) {
  return new Promise((resolve, reject) => {
    const req = http.request({ host: '127.0.0.1', port, path: target, headers, agent: false }, (res) => {
      const chunks = [];
      res.on('data', (c) => chunks.push(c));
      res.on('end', () => resolve({ status: res.statusCode, headers: res.headers, body: Buffer.concat(chunks).toString() }));
    });
    req.setTimeout(60000, () => req.destroy(new Error(`no answer to ${target}`)));
    req.on('error', reject);
    req.end();
  });
}

test('a folder URL without manifest.json answers a recorded manifest of its complete segments, by startFrame', async () => {
  const res = await get(port, '/examples/data/sub/');
  assert.equal(res.status, 200, res.body);
  assert.match(res.headers['content-type'], /^application\/json/);
  assert.equal(res.headers['cache-control'], 'no-cache');
  const m = JSON.parse(res.body);
  assert.equal(m.version, 1);
  assert.equal(m.type, 'recorded');
  assert.equal(m.endList, true);
  // half.json (truncated), .hidden.json, notes.txt and a link out of the data root are not listed;
  // a link to a file inside it is (a second copy of frame 0).
  const uris = m.segments.map((s) => s.uri);
  assert.deepEqual(uris.filter((u) => u !== 'link-in.json'), ['seg_0.json', 'seg_30.json', 'seg_60.json', 'seg_90.json', 'seg_120.json']);
  assert.ok(uris.includes('link-in.json'));
  assert.deepEqual(m.segments.filter((s) => s.uri.startsWith('seg_')).map((s) => s.startFrame), [0, 30, 60, 90, 120]);
  assert.equal(fs.existsSync(path.join(data, 'sub', 'manifest.json')), false, 'nothing written into the served folder');
  const again = await get(port, '/examples/data/sub/', { 'if-none-match': res.headers.etag });
  assert.equal(again.status, 304);
  assert.equal((await get(port, '/examples/data/sub')).status, 404, 'a folder URL ends with /');
});

test('a folder with a manifest.json answers that manifest; a folder of no segments is 404', async () => {
  const res = await get(port, '/examples/data/with/');
  assert.equal(res.status, 200);
  assert.equal(res.body, fs.readFileSync(path.join(data, 'with', 'manifest.json'), 'utf8'));
  assert.equal((await get(port, '/examples/data/')).status, 404);
  assert.equal((await get(port, '/examples/data/no-such-folder/')).status, 404);
  assert.equal((await get(port, '/examples/data/sub/seg_0.json/')).status, 404);
});

test('a half-written file is left out until it is complete', async () => {
  const dir = path.join(data, 'growing');
  writeSegments(dir, [0]);
  const full = tinySegment(30);
  fs.writeFileSync(path.join(dir, 'seg_30.json'), full.slice(0, full.length - 10));
  const first = JSON.parse((await get(port, '/examples/data/growing/')).body);
  assert.deepEqual(first.segments.map((s) => s.uri), ['seg_0.json']);
  fs.appendFileSync(path.join(dir, 'seg_30.json'), full.slice(full.length - 10));
  await new Promise((resolve) => setTimeout(resolve, 1100));   // a listing that left files out is kept 1 s
  const second = JSON.parse((await get(port, '/examples/data/growing/')).body);
  assert.deepEqual(second.segments.map((s) => s.uri), ['seg_0.json', 'seg_30.json']);
});

test('folder URLs never reach outside the data root', async () => {
  const targets = ['/examples/data/../', '/examples/data/../outside/', '/examples/data/%2e%2e/', '/examples/data/%2e%2e/outside/',
    '/examples/data/%2E%2E/outside/', '/examples/data/..%2foutside/', '/examples/data/sub/..%2f..%2foutside/', '/examples/data/sub%2f..%2f..%2foutside/',
    '/examples/data/escape-dir/', '/examples/data/escape-dir/./', '/examples/data/.dot/', '/examples/data/%2edot/', `/examples/data/${outside}/`,
    `/examples/data//${outside}/`, '/examples/data/%252e%252e/outside/', '/examples/data/..%5coutside/', '/examples/data/sub/%00/',
    '/examples/../', '/examples/', '/dist/', '/web/', '/dir/../', '/dir/%2e%2e/', '/dir/..%2f..%2foutside/', '/dir/.%2e/outside/'];
  for (const target of targets) {
    const res = await get(port, target);
    // '/examples/../' is '/' once parsed as a URL: the viewer (redirected to the --dir folder).
    if (res.status === 302) assert.equal(res.headers.location, '/?src=%2Fdir%2Fmanifest.json', target);
    else assert.ok(res.status === 404 || res.status === 400, `${target}: ${res.status}`);
    assert.ok(!res.body.includes('seg_5') && !res.body.includes('seg_6'), `${target} listed a file outside the data root`);
  }
  assert.deepEqual(fs.readdirSync(outside).sort(), ['seg_5.json', 'seg_6.json'], 'nothing written outside');
});

test('thousands of tiny files: listed within a bounded time; past the limit a quick 413', async () => {
  const t0 = Date.now();
  const res = await get(port, '/examples/data/many/');
  const took = Date.now() - t0;
  assert.equal(res.status, 200, res.body);
  const frames = JSON.parse(res.body).segments.map((s) => s.startFrame);
  assert.equal(frames.length, 3000);
  assert.deepEqual(frames, Array.from({ length: 3000 }, (_, i) => i));
  console.log(`# 3000 files listed in ${took} ms`);
  assert.ok(took < 30000, `took ${took} ms`);
  const t1 = Date.now();
  assert.equal((await get(port, '/examples/data/many/')).status, 200);
  assert.ok(Date.now() - t1 < 2000, 'the second answer comes from the cache');

  const small = await serve({ maxFolderSegments: 1000 });
  const t2 = Date.now();
  const refused = await get(small, '/examples/data/many/');
  assert.equal(refused.status, 413);
  assert.match(refused.body, /more than 1000 segment files/);
  assert.ok(Date.now() - t2 < 5000);
});

// A stand-in CLI: `manifest --help` works, `manifest DIR` runs `body` (a shell script).
function fakeCli(name, body) {
  const file = path.join(tmp.dir, name);
  fs.writeFileSync(file, `#!/bin/sh\nif [ "$1" = manifest ] && [ "$2" = --help ]; then exit 0; fi\n${body}\n`);
  fs.chmodSync(file, 0o755);
  return file;
}

test('a CLI that hangs is killed after the timeout: 504, and no process is left', async () => {
  const pidFile = path.join(tmp.dir, 'hang.pid');
  const hang = fakeCli('hang.sh', `echo $$ > ${pidFile}\nexec sleep 60`);
  const p = await serve({ cli: hang, folderTimeoutMs: 1000 });
  const t0 = Date.now();
  const res = await get(p, '/examples/data/sub/');
  assert.equal(res.status, 504);
  assert.match(res.body, /took longer than 1 s/);
  assert.ok(Date.now() - t0 < 5000);
  const pid = Number(fs.readFileSync(pidFile, 'utf8'));
  await new Promise((resolve) => setTimeout(resolve, 100));
  assert.throws(() => process.kill(pid, 0), { code: 'ESRCH' }, 'the hanging child was killed');
});

test('a CLI without the manifest command: 501 naming what to rebuild; no CLI at all: 404', async () => {
  const old = path.join(tmp.dir, 'old.sh');
  fs.writeFileSync(old, "#!/bin/sh\necho \"rigstream: unknown command '$1'\" >&2\nexit 2\n");
  fs.chmodSync(old, 0o755);
  const res = await get(await serve({ cli: old }), '/examples/data/sub/');
  assert.equal(res.status, 501);
  assert.match(res.body, /rigstream manifest/);
  assert.equal((await get(await serve({ cli: null }), '/examples/data/sub/')).status, 404);
});

test('/dir/ serves its manifest and only the files it lists, once the watcher wrote it', async () => {
  const manifest = await get(port, '/dir/manifest.json');
  assert.equal(manifest.status, 200);
  assert.equal(manifest.headers['cache-control'], 'public, max-age=1', 'a live manifest: caches may keep it a second');
  assert.equal(JSON.parse(manifest.body).push, '/events?path=%2Fdir%2Fmanifest.json', 'a live manifest gets its push channel');
  assert.equal((await get(port, '/dir/')).body, manifest.body);
  assert.equal((await get(port, '/dir/seg_0.json')).status, 200);
  assert.equal((await get(port, '/dir/seg_1.json')).status, 200);
  assert.equal((await get(port, '/dir/seg_2.json')).status, 404, 'a file the manifest does not list (being written)');
  assert.equal((await get(port, '/dir/nope.json')).status, 404);
  const sources = JSON.parse((await get(port, '/sources.json')).body).sources;
  assert.deepEqual(sources[0], { label: 'folder: producer', src: '/dir/manifest.json' });
  const home = await get(port, '/?speed=2');
  assert.equal(home.status, 302);
  assert.equal(home.headers.location, '/?speed=2&src=%2Fdir%2Fmanifest.json');
  assert.equal((await get(port, '/?src=%2Fexamples%2Fdata%2Fsub%2F')).status, 200);
  producerReady = false;
  const waiting = await get(port, '/dir/seg_0.json');
  assert.equal(waiting.status, 503);
  assert.equal(waiting.headers['retry-after'], '1');
  producerReady = true;
});

// A stand-in watcher (the real one is tested natively): lists the *.json files present each
// 50 ms into a live manifest, exits 1 on its first run (to be restarted), and on SIGTERM writes
// endList true and exits 0.
function fakeWatcher() {
  const file = path.join(tmp.dir, 'watcher.mjs');
  fs.writeFileSync(file, `#!${process.execPath}
import fs from 'node:fs';
const dir = process.argv[3];
const write = (endList) => {
  const segments = fs.readdirSync(dir).filter((n) => /^seg_\\d+\\.json$/.test(n)).map((n) => ({ uri: n, startFrame: +n.slice(4, -5), endFrame: +n.slice(4, -5) }));
  fs.writeFileSync(dir + '/manifest.json.tmp', JSON.stringify({ version: 1, type: 'live', endList, segments }));
  fs.renameSync(dir + '/manifest.json.tmp', dir + '/manifest.json');
};
if (!fs.existsSync(dir + '/.died')) { fs.writeFileSync(dir + '/.died', ''); process.exit(1); }
write(false);
setInterval(() => write(false), 50);
process.on('SIGTERM', () => { write(true); process.exit(0); });
`);
  fs.chmodSync(file, 0o755);
  return file;
}

test('LiveFolder restarts a watcher that dies and ends the stream after the quiet time', async () => {
  const dir = path.join(tmp.dir, 'live');
  writeSegments(dir, [0, 1]);
  const lines = [];
  const folder = new LiveFolder({ cli: fakeWatcher(), dir, urlPath: '/dir/', endAfterSeconds: 2, report: (l) => lines.push(l) });
  folder.start();
  try {
    assert.equal(await folder.ready(10000), true);
    assert.ok(lines.some((l) => /exited \(status 1\); restarting/.test(l)), lines.join('\n'));
    const read = () => JSON.parse(fs.readFileSync(path.join(dir, 'manifest.json'), 'utf8'));
    assert.equal(read().endList, false);
    writeSegments(dir, [2]);   // activity: the quiet time starts again
    const t0 = Date.now();
    while (!folder.ended && Date.now() - t0 < 15000) await new Promise((resolve) => setTimeout(resolve, 100));
    assert.equal(folder.ended, true, lines.join('\n'));
    assert.ok(Date.now() - t0 >= 1500, 'not before the quiet time');
    assert.equal(read().endList, true);
    assert.deepEqual(read().segments.map((s) => s.uri), ['seg_0.json', 'seg_1.json', 'seg_2.json']);
    assert.equal(folder.watcher.running, false);
    assert.ok(lines.some((l) => /ending its manifest/.test(l)));
  } finally {
    await folder.stop();
  }
});

test('LiveFolder: a folder already quiet at start is served only once ended (a recording)', async () => {
  const dir = path.join(tmp.dir, 'old');
  writeSegments(dir, [0, 1]);
  fs.writeFileSync(path.join(dir, '.died'), '');
  const hourAgo = new Date(Date.now() - 3600e3);
  for (const n of ['seg_0.json', 'seg_1.json']) fs.utimesSync(path.join(dir, n), hourAgo, hourAgo);
  const folder = new LiveFolder({ cli: fakeWatcher(), dir, urlPath: '/dir/', endAfterSeconds: 30, report: () => {} });
  folder.start();
  try {
    assert.equal(await folder.ready(15000), true);
    assert.equal(folder.ended, true);
    assert.equal(JSON.parse(fs.readFileSync(path.join(dir, 'manifest.json'), 'utf8')).endList, true);
  } finally {
    await folder.stop();
  }
});

// Polls `fn` until it returns something truthy (every 50 ms, at most `ms`).
async function until(fn, ms = 15000, what = 'condition') {
  const t0 = Date.now();
  for (;;) {
    const value = fn();
    if (value) return value;
    if (Date.now() - t0 > ms) throw new Error(`timed out waiting for ${what}`);
    await new Promise((resolve) => setTimeout(resolve, 50));
  }
}

// Process ids whose parent is `pid` (Linux /proc).
function childrenOf(pid) {
  const out = [];
  for (const name of fs.readdirSync('/proc')) {
    if (!/^\d+$/.test(name)) continue;
    try {
      const stat = fs.readFileSync(`/proc/${name}/stat`, 'utf8');
      if (Number(stat.slice(stat.lastIndexOf(')') + 2).split(' ')[1]) === pid) out.push(Number(name));
    } catch { /* gone meanwhile */ }
  }
  return out;
}

// `main.mjs --dir DIR` (no end after a quiet time) on a free port, once it listens.
async function startMain(dir) {
  const server = spawn(process.execPath, [MAIN, '--port', '0', '--no-live', '--cli', cli, '--data', data, '--dir', dir, '--dir-end-after', '0'],
    { stdio: ['ignore', 'pipe', 'pipe'] });
  let out = '', err = '';
  server.stdout.on('data', (c) => { out += c; });
  server.stderr.on('data', (c) => { err += c; });
  const exited = new Promise((resolve) => server.on('close', (code) => resolve(code)));
  await until(() => /http:\/\/127\.0\.0\.1:\d+\/ /.test(out), 15000, 'the server');
  return { server, stderr: () => err, exited };
}

test('main.mjs --dir: the watcher is restarted when it dies, and ends the manifest when the server stops', async () => {
  const dir = path.join(tmp.dir, 'main-dir');
  writeSegments(dir, [0, 1]);
  const { server, stderr, exited } = await startMain(dir);
  try {
    const manifestFile = path.join(dir, 'manifest.json');
    const read = () => { try { return JSON.parse(fs.readFileSync(manifestFile, 'utf8')); } catch { return null; } };
    await until(() => read()?.segments.length === 2, 15000, 'the live manifest');
    assert.equal(read().endList, false);
    const first = await until(() => childrenOf(server.pid)[0], 5000, 'the watcher');
    process.kill(first, 'SIGKILL');
    await until(() => /rigstream manifest --watch exited \(SIGKILL\); restarting/.test(stderr()), 15000, 'the restart message');
    const second = await until(() => childrenOf(server.pid).find((p) => p !== first), 15000, 'a new watcher');
    writeSegments(dir, [2]);
    await until(() => read()?.segments.length === 3, 15000, 'the restarted watcher listing a new file');
    server.kill('SIGTERM');
    assert.equal(await exited, 0, stderr());
    assert.throws(() => process.kill(second, 0), { code: 'ESRCH' }, 'the watcher stopped with the server');
    assert.equal(read().endList, true, 'the watcher ended the manifest');
  } finally {
    server.kill('SIGKILL');
  }
});

test('main.mjs --dir: `rigstream manifest DIR --end` (the producer is done) ends the stream; later files are reported', async () => {
  const dir = path.join(tmp.dir, 'main-end');
  writeSegments(dir, [0, 1]);
  const { server, stderr, exited } = await startMain(dir);
  try {
    const read = () => { try { return JSON.parse(fs.readFileSync(path.join(dir, 'manifest.json'), 'utf8')); } catch { return null; } };
    await until(() => read()?.segments.length === 2, 15000, 'the live manifest');
    const watcher = childrenOf(server.pid)[0];
    assert.equal(runCli(['manifest', dir, '--end']).status, 0);
    await until(() => /was ended \(endList true\): stopping the watcher/.test(stderr()), 15000, 'the server noticing the end');
    await until(() => !childrenOf(server.pid).includes(watcher), 15000, 'the watcher to stop');
    writeSegments(dir, [2]);
    await until(() => /seg_2\.json appeared in .* after its stream ended/.test(stderr()), 15000, 'the late file reported');
    assert.equal(read().endList, true);
    assert.equal(read().segments.length, 2, 'an ended stream does not grow');
    server.kill('SIGTERM');
    assert.equal(await exited, 0, stderr());
  } finally {
    server.kill('SIGKILL');
  }
});

test('main.mjs --dir: a missing folder or a CLI without `manifest` is a usage error (exit 2)', () => {
  const missing = spawnSync(process.execPath, [MAIN, '--port', '0', '--no-live', '--cli', cli, '--dir', path.join(tmp.dir, 'nope')], { encoding: 'utf8', timeout: 15000 });
  assert.equal(missing.status, 2);
  assert.match(missing.stderr, /--dir .*nope: not a folder/);
  const old = path.join(tmp.dir, 'old2.sh');
  fs.writeFileSync(old, '#!/bin/sh\nexit 2\n');
  fs.chmodSync(old, 0o755);
  const noCommand = spawnSync(process.execPath, [MAIN, '--port', '0', '--no-live', '--cli', old, '--dir', producer], { encoding: 'utf8', timeout: 15000 });
  assert.equal(noCommand.status, 2);
  assert.match(noCommand.stderr, /--dir needs `rigstream manifest`/);
  const badValue = spawnSync(process.execPath, [MAIN, '--dir-end-after', '-1'], { encoding: 'utf8', timeout: 15000 });
  assert.equal(badValue.status, 2);
  assert.match(badValue.stderr, /--dir-end-after must be a number/);
});
