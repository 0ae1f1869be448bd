// A manifest whose second segment is missing (HTTP 404) and third has a corrupt rig (truncated
// zfp stream): the error banner names both, the gap shows no rigs and the corrupt segment only
// its good rig (partial decoding, the player's default; no stale pose), and playback continues
// with the remaining segments, whose joints still match forward kinematics.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import { spawnSync } from 'node:child_process';
import {
  tempDir, encodeSegment, dumpSegment, rawSegment, humanoidRig, ballRig, writeManifest, startServer,
  launchBrowser, openViewer, stateAt, fkAtFrame, maxDistance, cli,
} from './support.mjs';
import { DEFAULT_BONE_LENGTHS, DEFAULT_OFFSETS } from '../../web/three/skeleton.js';

let srv, browser, page, last, corruptPath;
before(async () => {
  const data = tempDir();
  const dir = path.join(data, 'broken');
  fs.mkdirSync(dir);
  const ranges = [[0, 9], [10, 19], [20, 29], [30, 39]];
  const files = ranges.map(([s, e], i) => encodeSegment(rawSegment(s, e, [humanoidRig('A', s, e, { withLengths: true }), ballRig('ball', s, e)]), path.join(dir, `seg-${i}.json`)));
  last = dumpSegment(files[3]);
  fs.rmSync(files[1]);                                   // missing
  const seg = JSON.parse(fs.readFileSync(files[2], 'utf8'));
  seg.rigs[0].boneRot = seg.rigs[0].boneRot.slice(0, 24); // corrupt: truncated zfp stream
  fs.writeFileSync(files[2], JSON.stringify(seg));
  fs.writeFileSync(path.join(dir, 'cut.json'), fs.readFileSync(files[0], 'utf8').slice(0, 300));  // not JSON any more
  // What the native decoder says about it: the viewer must name the same JSON path.
  const native = spawnSync(cli, ['dump', files[2]], { encoding: 'utf8' });
  assert.equal(native.status, 1);
  corruptPath = /^rigstream: error: ([^:]+):/.exec(native.stderr)[1];
  writeManifest(path.join(dir, 'manifest.json'), { version: 1, type: 'recorded', fps: 30, endList: true,
    segments: ranges.map(([s, e], i) => ({ uri: `seg-${i}.json`, startFrame: s, endFrame: e })) });
  writeManifest(path.join(dir, 'v2.json'), { version: 2, segments: [{ uri: 'seg-0.json', startFrame: 0, endFrame: 9 }] });
  srv = await startServer(data);
  browser = await launchBrowser();
  page = await openViewer(browser, srv.base, '/examples/data/broken/manifest.json', 'autoplay=0&loop=0');
});
after(async () => { await browser?.close(); await srv?.close(); });

test('missing and corrupt segments show in the error banner with their cause', async () => {
  await stateAt(page, 15);
  await stateAt(page, 25);
  const errors = await page.evaluate(() => window.rigstreamViewer.errors());
  assert.equal(errors.length, 2, JSON.stringify(errors));
  assert.match(errors.find((e) => e.includes('seg-1.json')), /HTTP 404.*\[HTTP_404\]/);
  const corrupt = errors.find((e) => e.includes('seg-2.json'));
  assert.ok(corrupt.includes(`${corruptPath}:`), `${corrupt} should name ${corruptPath}`);
  assert.match(corrupt, /\[[A-Z0-9_]+\]$/);
  assert.equal(await page.locator('#errors').isVisible(), true);
  assert.equal(await page.locator('#errors li').count(), 2);
});

test('frames of the missing segment show no rigs, those of the corrupt one only its good rig', async () => {
  assert.deepEqual((await stateAt(page, 15)).rigs, []);
  assert.deepEqual((await stateAt(page, 25)).rigs.map((r) => r.id), ['ball'], 'rig A (corrupt) is not drawn, the ball is');
  assert.equal((await stateAt(page, 5)).rigs.length, 2);
});

test('playback runs through the gap and plays the last segment correctly', async () => {
  await page.evaluate(async () => {
    const v = window.rigstreamViewer;
    await v.seek(5);
    v.player.setSpeed(8);
    v.play();
  });
  await page.waitForFunction(() => window.rigstreamViewer.state().frame >= 39, null, { timeout: 30000 });
  const state = await stateAt(page, 35);
  const want = fkAtFrame(last.rigs[0], 35, { lengths: DEFAULT_BONE_LENGTHS, offsets: DEFAULT_OFFSETS });
  const a = state.rigs.find((r) => r.id === 'A');
  assert.ok(maxDistance(a.joints, want) <= 1e-4);
  assert.equal((await page.evaluate(() => window.rigstreamViewer.errors())).length, 2, 'no new errors');
});

test('a single segment with a corrupt rig plays the rest and names the rig; one that is not JSON rejects ready', async () => {
  const p = await browser.newPage();
  await p.goto(`${srv.base}/?src=${encodeURIComponent('/examples/data/broken/seg-2.json')}&autoplay=0`);
  assert.equal(await p.evaluate(() => window.rigstreamViewer.ready.then(() => 'resolved', (e) => e.code)), 'resolved');
  assert.deepEqual((await p.evaluate(() => window.rigstreamViewer.state())).rigs.map((r) => r.id), ['ball']);
  assert.match(await p.locator('#errors li').first().textContent(), new RegExp(`rig A not shown in frames 20-29: ${corruptPath.replace(/[[\].]/g, '\\$&')}: `));
  await p.close();
  const q = await browser.newPage();
  await q.goto(`${srv.base}/?src=${encodeURIComponent('/examples/data/broken/cut.json')}`);
  const result = await q.evaluate(() => window.rigstreamViewer.ready.then(() => 'resolved', (e) => e.code));
  assert.match(result, /^JSON_[A-Z_]+$/);
  assert.ok((await q.locator('#errors li').first().textContent()).includes('cut.json'));
  await q.close();
});

test('a manifest of another version rejects ready with the field named', async () => {
  const p = await browser.newPage();
  await p.goto(`${srv.base}/?src=${encodeURIComponent('/examples/data/broken/v2.json')}`);
  const result = await p.evaluate(() => window.rigstreamViewer.ready.then(() => 'resolved', (e) => `${e.code} ${e.path}`));
  assert.equal(result, 'BAD_MANIFEST version');
  assert.match(await p.locator('#errors li').first().textContent(), /version: unsupported manifest version 2/);
  await p.close();
});

test('RigLoader limits apply in its decoder worker, per loader', async () => {
  const result = await page.evaluate(async () => {
    const { RigLoader } = await import('/web/three/index.js');
    const strict = new RigLoader(undefined, { limits: { maxFrames: 9 } });
    const exact = new RigLoader(undefined, { limits: { maxFrames: 10 } });
    const url = '/examples/data/broken/seg-0.json';     // frames 0..9
    let rejected;
    try { await strict.loadAsync(url); rejected = 'resolved'; } catch (e) { rejected = `${e.code}|${e.message}`; }
    const segment = await exact.loadAsync(url);
    // Both loaders made their own pool (a WorkerDecoder has a size; a main-thread Decoder has none).
    const inWorkers = (await strict._decoder).size === 1 && (await exact._decoder).size === 1;
    strict.dispose();
    exact.dispose();
    return { rejected, frames: segment.rigs[0].frameCount, inWorkers };
  });
  assert.equal(result.inWorkers, true, 'both loaders decoded in their workers');
  assert.match(result.rejected, /^LIMIT_EXCEEDED\|RigLoader: /);
  assert.equal(result.frames, 10);
});
