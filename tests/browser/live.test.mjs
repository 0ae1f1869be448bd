// Live edge following: the test publishes a live stream into the served data folder, one 0.5 s
// segment every 0.5 s with an atomically rewritten manifest (as the simulator does), and the viewer
// must follow it (playhead advancing with the edge, never past it, all rigs shown thanks to the
// jitter buffer), fed by the server's SSE push channel, then finish playing when the manifest ends.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import { tempDir, encodeSegment, rawSegment, humanoidRig, ballRig, writeManifest, startServer, launchBrowser, openViewer } from './support.mjs';

const FRAMES = 15;           // 0.5 s at 30 fps
const TOTAL = 24;            // 12 s of stream
const TARGET = 1.5;          // seconds of target latency asked of the player
let srv, browser, dir, staged, published = 0, timer;

function publish(count, endList = false) {
  for (; published < count; published++) fs.copyFileSync(staged[published], path.join(dir, path.basename(staged[published])));
  writeManifest(path.join(dir, 'manifest.json'), { version: 1, type: 'live', fps: 30, endList,
    segments: staged.slice(0, published).map((f, i) => ({ uri: path.basename(f), startFrame: i * FRAMES, endFrame: i * FRAMES + FRAMES - 1 })) });
}

before(async () => {
  const data = tempDir();
  dir = path.join(data, 'live');
  const stage = path.join(data, 'stage');
  fs.mkdirSync(dir);
  fs.mkdirSync(stage);
  staged = Array.from({ length: TOTAL }, (_, i) => {
    const s = i * FRAMES, e = s + FRAMES - 1;
    return encodeSegment(rawSegment(s, e, [humanoidRig('A', s, e), humanoidRig('B', s, e, { x: 2, seed: 3 }), ballRig('ball', s, e)]), path.join(stage, `seg-${String(i).padStart(5, '0')}.json`));
  });
  publish(4);
  srv = await startServer(data);
  browser = await launchBrowser();
});
after(async () => { clearInterval(timer); await browser?.close(); await srv?.close(); });

test('the viewer follows the live edge, then ends with the stream', async () => {
  const page = await openViewer(browser, srv.base, '/examples/data/live/manifest.json', `latency=${TARGET}`);
  timer = setInterval(() => { if (published < TOTAL - 2) publish(published + 1); }, FRAMES / 30 * 1000);
  const samples = [];
  for (let i = 0; i < 24; i++) {
    await page.waitForTimeout(250);
    samples.push(await page.evaluate(() => ({ ...window.rigstreamViewer.live(), frame: window.rigstreamViewer.state().frame,
      rigs: window.rigstreamViewer.state().rigs.length, push: window.rigstreamViewer.player.timeline.pushConnected,
      badge: !document.getElementById('live').hidden})));
  }
  clearInterval(timer);
  const end = samples[samples.length - 1];
  assert.ok(samples.every((s) => s.live && s.badge), 'live mode with the LIVE badge');
  assert.equal(end.push, true, 'push channel connected');
  for (let i = 1; i < samples.length; i++) assert.ok(samples[i].frame >= samples[i - 1].frame, 'playhead never goes back');
  assert.ok(end.frame > samples[0].frame + 60, `playhead advanced: ${samples[0].frame} -> ${end.frame}`);
  assert.ok(end.edge > 4 * FRAMES - 1, 'the manifest grew');
  // Following, not stuck: the playhead moved at least half as far as the edge did, never past
  // it, and never needed the emergency jump. The latency itself is reported, not asserted (wall
  // clock on a shared machine; the controller's thresholds are unit-tested in units.test.mjs).
  const late = samples.slice(8);
  assert.ok(end.frame - late[0].frame >= 0.5 * (end.edge - late[0].edge), `playhead ${late[0].frame} -> ${end.frame}, edge ${late[0].edge} -> ${end.edge}`);
  assert.ok(samples.every((s) => s.frame <= s.edge && s.mode !== 'jumped'));
  const mean = late.reduce((n, s) => n + s.latency, 0) / late.length;
  console.log(`# live: target ${TARGET} s, mean latency ${mean.toFixed(2)} s, max ${Math.max(...late.map((s) => s.latency)).toFixed(2)} s, modes ${[...new Set(late.map((s) => s.mode))].join(',')}`);
  assert.ok(late.every((s) => s.rigs === 3), 'all rigs shown while live');

  publish(TOTAL, true);
  await page.waitForFunction(() => !window.rigstreamViewer.live().live, null, { timeout: 10000 });
  await page.waitForFunction((last) => window.rigstreamViewer.state().frame >= last, TOTAL * FRAMES - 1, { timeout: 20000 });
  assert.deepEqual(await page.evaluate(() => window.rigstreamViewer.errors()), []);
  assert.deepEqual(page.problems, []);
});
