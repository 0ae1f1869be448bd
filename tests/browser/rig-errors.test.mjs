// The viewer's side of partially decoded segments: in a segment whose rig B has a corrupt
// boneRot stream (cut short in the file), the loader's default partial decode keeps A and the
// ball, lists B in `errors` (JSON path + code, the same path the native CLI names), and the
// viewer shows that rig's error in the banner once while the segment's other rigs are drawn;
// B is back in the segments that have it. With { partial: false } the same segment is one
// whole-segment error.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import { spawnSync } from 'node:child_process';
import { cli, tempDir, encodeSegment, rawSegment, humanoidRig, ballRig, writeManifest, startServer, launchBrowser, openViewer } from './support.mjs';

const SRC = '/examples/data/partial/manifest.json';
let srv, browser, page, nativeError;
before(async () => {
  const data = tempDir();
  const dir = path.join(data, 'partial');
  fs.mkdirSync(dir);
  const ranges = [[0, 9], [10, 19], [20, 29]];
  ranges.forEach(([s, e], i) => encodeSegment(rawSegment(s, e, [humanoidRig('A', s, e), humanoidRig('B', s, e, { x: 2, seed: 4 }), ballRig('ball', s, e)]), path.join(dir, `seg-${i}.json`)));
  // Cut rig B's boneRot stream of seg-1 to a quarter (whole base64 quads): a truncated zfp stream.
  const file = path.join(dir, 'seg-1.json');
  const json = JSON.parse(fs.readFileSync(file, 'utf8'));
  const rigB = json.rigs.find((r) => r.id === 'B');
  const key = 'boneRot' in rigB ? 'boneRot' : 'rot';
  rigB[key] = rigB[key].slice(0, Math.floor(rigB[key].length / 16) * 4);
  fs.writeFileSync(file, JSON.stringify(json));
  const native = spawnSync(cli, ['dump', file], { encoding: 'utf8' });
  assert.equal(native.status, 1, 'the native CLI rejects the corrupt segment');
  nativeError = native.stderr.trim();
  writeManifest(path.join(dir, 'manifest.json'), { version: 1, type: 'recorded', fps: 30, endList: true,
    segments: ranges.map(([s, e], i) => ({ uri: `seg-${i}.json`, startFrame: s, endFrame: e })) });
  srv = await startServer(data);
  browser = await launchBrowser();
  page = await openViewer(browser, srv.base, SRC, 'autoplay=0&loop=0');
});
after(async () => { await browser?.close(); await srv?.close(); });

test('a rig broken in one segment is reported with its path and code; the other rigs are drawn', async () => {
  const result = await page.evaluate(async () => {
    const v = window.rigstreamViewer;
    const ids = async (frame) => { await v.seek(frame); return v.state().rigs.map((r) => r.id).sort(); };
    const out = { at5: await ids(5), at15: await ids(15), at25: await ids(25) };
    await ids(15);                       // seen again: not reported twice
    out.errors = v.errors();
    out.banner = !document.getElementById('errors').hidden;
    return out;
  });
  assert.deepEqual(result.at5, ['A', 'B', 'ball']);
  assert.deepEqual(result.at15, ['A', 'ball'], 'the broken rig only is missing');
  assert.deepEqual(result.at25, ['A', 'B', 'ball']);
  assert.equal(result.errors.length, 1, result.errors.join('\n'));
  const line = /^seg-1\.json: rig B not shown in frames 10-19: (rigs\[1\]\.(?:boneRot|rot)): .+ \[([A-Z_]+)\]$/.exec(result.errors[0]);
  assert.ok(line, result.errors[0]);
  assert.ok(nativeError.includes(`${line[1]}: `), `the same JSON path as the native CLI: ${nativeError}`);
  assert.match(line[2], /^ZFP_/);
  assert.equal(result.banner, true);
  assert.deepEqual(page.problems, []);
});

test('with partial: false the same segment fails as a whole', async () => {
  const codes = await page.evaluate(async () => {
    const { RigLoader } = await import('/web/three/index.js');
    const strict = new RigLoader(undefined, { partial: false, worker: false });
    const loose = new RigLoader(undefined, { worker: false });
    const url = '/examples/data/partial/seg-1.json';
    const out = {};
    try { await strict.loadAsync(url); out.strict = 'decoded'; } catch (e) { out.strict = `${e.code} ${e.path}`; }
    const segment = await loose.loadAsync(url);
    out.loose = { rigs: segment.rigs.map((r) => r.id), errors: segment.errors.map((e) => `${e.id} ${e.code} ${e.path}`) };
    strict.dispose();
    loose.dispose();
    return out;
  });
  assert.match(codes.strict, /^ZFP_[A-Z_]+ rigs\[1\]\.(boneRot|rot)$/);
  assert.deepEqual(codes.loose.rigs, ['A', 'ball']);
  assert.deepEqual(codes.loose.errors, [codes.strict.replace(/^(\S+) /, 'B $1 ')]);
});
