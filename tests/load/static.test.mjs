// A producer's folder served by nginx alone (tools/nginx-cache.sh --static DIR), no Node server:
// segment files are written into the folder one by one (each in two halves, with a pause, as a
// slow writer would), `rigstream manifest DIR --watch` keeps DIR/manifest.json, and a client
// following it through nginx the way the player does gets every segment, byte for byte, with the
// headers docs/manifest.md asks of a static server (immutable segments, a one-second manifest,
// CORS everywhere, errors never cached), until the stream ends.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import http from 'node:http';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { spawnSync } from 'node:child_process';
import { cliPath, get, sha256, startNginx, startProcess } from './harness.mjs';

const SEGMENTS = 8;
const sleep = (ms) => new Promise((resolve) => setTimeout(resolve, ms));

test('nginx --static serves a folder while a producer writes it; a follower gets every segment', async () => {
  const tmp = fs.mkdtempSync(path.join(os.tmpdir(), 'rigstream-static-'));
  const stage = path.join(tmp, 'stage');
  const dir = path.join(tmp, 'served');
  fs.mkdirSync(dir);
  const made = spawnSync(cliPath(), ['simulate', '--seconds', String(SEGMENTS / 2), '--segment', '0.5', '--players', '6', '--out', stage], { encoding: 'utf8' });
  assert.equal(made.status, 0, made.stderr);
  const files = fs.readdirSync(stage).filter((f) => f.startsWith('seg-')).sort();
  assert.equal(files.length, SEGMENTS);
  const watcher = await startProcess(cliPath(), ['manifest', dir, '--watch', '--poll-ms', '100'], null);
  let nginx = null;
  try {
    nginx = await startNginx({ staticDir: dir });
    const follower = follow(nginx.base);
    for (const name of files) {                 // the producer
      const bytes = fs.readFileSync(path.join(stage, name));
      const half = bytes.length >> 1;
      fs.writeFileSync(path.join(dir, name), bytes.subarray(0, half));
      await sleep(250);
      fs.appendFileSync(path.join(dir, name), bytes.subarray(half));
      await sleep(150);
    }
    await sleep(500);
    const ended = spawnSync(cliPath(), ['manifest', dir, '--end'], { encoding: 'utf8' });
    assert.equal(ended.status, 0, ended.stderr);
    const seen = await follower;
    assert.deepEqual(seen.errors, []);
    assert.equal(seen.ended, true, 'the follower saw endList');
    assert.deepEqual([...seen.got.keys()].sort(), files, 'every segment, none half-written');
    for (const name of files) assert.equal(seen.got.get(name), sha256(fs.readFileSync(path.join(stage, name))), name);
    await checkHeaders(nginx.base, files[0]);
  } finally {
    await nginx?.stop();
    await watcher.stop();
    fs.rmSync(tmp, { recursive: true, force: true });
  }
});

// Polls the manifest (If-None-Match, every 250 ms) and fetches each listed segment once, until
// the manifest ends or 30 s passed.
async function follow(base) {
  const agent = new http.Agent({ keepAlive: true, maxSockets: 2 });
  const manifestUrl = new URL('/manifest.json', base);
  const got = new Map();
  const errors = [];
  let etag = null;
  let ended = false;
  for (const t0 = Date.now(); !ended && Date.now() - t0 < 30000; await sleep(250)) {
    const res = await get(agent, manifestUrl, etag ? { 'if-none-match': etag } : {});
    if (res.status === 404) continue;           // the watcher has not written it yet
    if (res.status === 304) continue;
    if (res.status !== 200) { errors.push(`manifest: HTTP ${res.status}`); continue; }
    etag = res.headers.etag;
    const m = JSON.parse(res.body);
    for (const s of m.segments) {
      if (got.has(s.uri)) continue;
      const seg = await get(agent, new URL(s.uri, manifestUrl));
      if (seg.status === 200) got.set(s.uri, sha256(seg.body)); else errors.push(`${s.uri}: HTTP ${seg.status}`);
    }
    ended = m.endList === true;
  }
  agent.destroy();
  return { got, errors, ended };
}

async function checkHeaders(base, segment) {
  const agent = new http.Agent();
  const seg = await get(agent, new URL(`/${segment}`, base));
  assert.equal(seg.headers['cache-control'], 'public, max-age=31536000, immutable');
  assert.equal(seg.headers['content-type'], 'application/json; charset=utf-8');
  assert.equal(seg.headers['access-control-allow-origin'], '*');
  const manifest = await get(agent, new URL('/manifest.json', base));
  assert.equal(manifest.headers['cache-control'], 'public, max-age=1');
  assert.equal(manifest.headers['access-control-allow-origin'], '*');
  assert.equal((await get(agent, new URL('/manifest.json', base), { 'if-none-match': manifest.headers.etag })).status, 304);
  const missing = await get(agent, new URL('/seg-99999.json', base));
  assert.equal(missing.status, 404);
  assert.equal(missing.headers['access-control-allow-origin'], '*', 'a 404 a player can read');
  assert.equal(missing.headers['cache-control'], 'no-store');
  for (const hidden of ['/manifest.json.tmp', '/.hidden']) assert.equal((await get(agent, new URL(hidden, base))).status, 404, hidden);
  agent.destroy();
}
