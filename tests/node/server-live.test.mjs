// The live simulated game of `npm start` survives its simulator dying: main.mjs restarts it with
// back-off (a bounded number of times in a row), each run in its own folder so that no segment
// URL, cached as immutable, is ever written twice; the stable /examples/data/live/manifest.json
// follows the new run (a restart at frame 0, as followers expect one), and is ended once the
// simulator is not restarted any more.
import { test, after } from 'node:test';
import assert from 'node:assert/strict';
import http from 'node:http';
import fs from 'node:fs';
import path from 'node:path';
import { spawn } from 'node:child_process';
import { superviseChild } from '../../web/server/child.mjs';
import { ROOT, tempDir } from './helpers.mjs';

const MAIN = path.join(ROOT, 'web', 'server', 'main.mjs');
const tmp = tempDir();
after(() => tmp.cleanup());

// A stand-in `rigstream simulate`: writes one segment naming its run and a live manifest into its
// --out folder (the last argument); the first run then dies with status 1, the second after 3 s
// with status 2 (a usage error: not restarted).
function fakeSimulator() {
  const file = path.join(tmp.dir, 'fake-simulate.sh');
  const counter = path.join(tmp.dir, 'runs');
  fs.writeFileSync(file, `#!/bin/sh
for out; do :; done
n=$(cat '${counter}' 2>/dev/null || echo 0); n=$((n + 1)); echo $n > '${counter}'
echo "{\\"run\\":$n}" > "$out/seg-00000.json"
echo '{"version":1,"type":"live","segments":[{"uri":"seg-00000.json","startFrame":0,"endFrame":0}],"endList":false}' > "$out/manifest.json.tmp"
mv "$out/manifest.json.tmp" "$out/manifest.json"
if [ $n -eq 1 ]; then sleep 0.5; echo "fake simulator: crashed" >&2; exit 1; fi
sleep 3; exit 2
`);
  fs.chmodSync(file, 0o755);
  return file;
}

function get(port, target) {
  return new Promise((resolve, reject) => {
    http.get({ host: '127.0.0.1', port, path: target, agent: false }, (res) => {
      let body = '';
      res.on('data', (c) => { body += c; });
      res.on('end', () => resolve({ status: res.statusCode, headers: res.headers, body }));
    }).on('error', reject);
  });
}

async function until(fn, ms, what) {
  const t0 = Date.now();
  for (;;) {
    const value = await fn();
    if (value) return value;
    if (Date.now() - t0 > ms) throw new Error(`timed out waiting for ${what}`);
    await new Promise((resolve) => setTimeout(resolve, 50));
  }
}

test('fault: a live simulator that dies is restarted in a new run folder; ended once not restarted', async () => {
  const data = path.join(tmp.dir, 'data');
  fs.mkdirSync(data);
  const server = spawn(process.execPath, [MAIN, '--port', '0', '--cli', fakeSimulator(), '--data', data], { stdio: ['ignore', 'pipe', 'pipe'] });
  let out = '', err = '';
  server.stdout.on('data', (c) => { out += c; });
  server.stderr.on('data', (c) => { err += c; });
  try {
    const port = Number((await until(() => /http:\/\/127\.0\.0\.1:(\d+)\//.exec(out), 15000, 'the server'))[1]);
    await until(() => /live simulator exited \(status 1\); restarting in 0\.5 s/.test(err), 15000, `a restart (stderr: ${err})`);
    const manifest = await until(async () => {
      const m = JSON.parse((await get(port, '/examples/data/live/manifest.json')).body);
      return m.segments[0].uri.endsWith('-2/seg-00000.json') && m;
    }, 15000, 'the stable manifest to follow the second run');
    assert.equal(manifest.endList, false);
    const runs = fs.readdirSync(path.join(data, 'live')).filter((n) => n.startsWith('run-')).sort((a, b) => a.slice(-1) - b.slice(-1));
    assert.equal(runs.length, 2, 'one folder per run');
    for (const [i, run] of runs.entries()) {
      const seg = await get(port, `/examples/data/live/${run}/seg-00000.json`);
      assert.deepEqual(JSON.parse(seg.body), { run: i + 1 }, 'each run keeps its own segment URLs');
      assert.equal(seg.headers['cache-control'], 'public, max-age=31536000, immutable');
    }
    await until(() => /usage error, not restarted/.test(err), 15000, 'the second run to end');
    const ended = await until(async () => {
      const m = JSON.parse((await get(port, '/examples/data/live/manifest.json')).body);
      return m.endList === true && m;
    }, 15000, 'the stable manifest to be ended');
    assert.ok(ended.segments[0].uri.endsWith('-2/seg-00000.json'));
    assert.match(err, /stream ended/);
  } finally {
    server.kill('SIGTERM');
    await new Promise((resolve) => server.on('close', resolve));
  }
});

test('fault: restarts are bounded: a child that always fails is given up after maxRestarts', async () => {
  const lines = [];
  let starts = 0;
  let resolveGaveUp;
  const gaveUp = new Promise((resolve) => { resolveGaveUp = resolve; });
  superviseChild({ name: 'failing', command: process.execPath, args: () => ['-e', 'process.exit(1)'], restart: true,
    maxRestarts: 3, delaysMs: [20, 40], onSpawn: () => { starts++; },
    report: (line) => { lines.push(line); if (/not restarted again/.test(line)) resolveGaveUp(); } });
  await gaveUp;
  assert.equal(starts, 4, 'the first start and three restarts');
  assert.equal(lines.filter((l) => /restarting in/.test(l)).length, 3);
  assert.match(lines.at(-1), /failing exited \(status 1\); not restarted again after 3 restarts in a row/);
});
