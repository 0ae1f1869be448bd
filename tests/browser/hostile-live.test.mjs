// A live stream that misbehaves, in the viewer page (a stream published during the test into
// the served data folder, one 0.5 s segment per 0.5 s): a listed segment that never appears
// (404) is reported once and playback goes on; a source that stops updating shows the stalled
// badge and recovers; a manifest that breaks for a while is one banner line with a count, with
// the segment error still shown; and a restarted game (frame numbers from 0, the same segment
// names, served as immutable) is followed within seconds.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import { tempDir, encodeSegment, rawSegment, humanoidRig, ballRig, writeManifest, startServer, launchBrowser, openViewer } from './support.mjs';

const FRAMES = 15;            // 0.5 s at 30 fps
const MISSING = 8;            // listed, never uploaded
let srv, browser, dir, timer;

function stage(folder, count, rigsOf) {
  fs.mkdirSync(folder);
  return Array.from({ length: count }, (_, i) => {
    const s = i * FRAMES, e = s + FRAMES - 1;
    return encodeSegment(rawSegment(s, e, rigsOf(s, e)), path.join(folder, `seg-${String(i).padStart(5, '0')}.json`));
  });
}

// Publishes the first `count` staged segments of `game` (the segment files, then the manifest).
function publish(game, count) {
  for (let i = game.published; i < count; i++) if (i !== game.skip) fs.copyFileSync(game.files[i], path.join(dir, path.basename(game.files[i])));
  game.published = Math.max(game.published, count);
  writeManifest(path.join(dir, 'manifest.json'), { version: 1, type: 'live', fps: 30, endList: false,
    segments: game.files.slice(0, count).map((f, i) => ({ uri: path.basename(f), startFrame: i * FRAMES, endFrame: i * FRAMES + FRAMES - 1 })) });
}

function publishEvery(game, upTo) {
  clearInterval(timer);
  timer = setInterval(() => { if (game.published < upTo) publish(game, game.published + 1); }, FRAMES / 30 * 1000);
}

let first, second;
before(async () => {
  const data = tempDir();
  dir = path.join(data, 'live');
  fs.mkdirSync(dir);
  first = { files: stage(path.join(data, 'game1'), 16, (s, e) => [humanoidRig('A', s, e), humanoidRig('B', s, e, { x: 2, seed: 3 }), ballRig('ball', s, e)]), published: 0, skip: MISSING };
  second = { files: stage(path.join(data, 'game2'), 40, (s, e) => [humanoidRig('C', s, e, { seed: 9 })]), published: 0, skip: -1 };
  publish(first, 4);
  srv = await startServer(data);
  browser = await launchBrowser();
});
after(async () => { clearInterval(timer); await browser?.close(); await srv?.close(); });

const live = (page) => page.evaluate(() => ({ ...window.rigstreamViewer.live(), frame: window.rigstreamViewer.state().frame,
  rigs: window.rigstreamViewer.state().rigs.map((r) => r.id), errors: window.rigstreamViewer.errors() }));

test('missing segment, stalled source, broken manifest, restarted game', async () => {
  const page = await openViewer(browser, srv.base, '/examples/data/live/manifest.json', 'latency=1.5&stale=2');
  publishEvery(first, 16);
  // 1. the segment that never came: one banner line, and the segments after it play. The
  // latency around it is printed (not asserted: wall clock on a shared machine).
  const samples = [];
  const deadline = Date.now() + 25000;
  while (Date.now() < deadline) {
    const v = await live(page);
    samples.push(v);
    if (v.frame > 9 * FRAMES + 5 && v.edge >= 16 * FRAMES - 1) break;
    await page.waitForTimeout(250);
  }
  const around = samples.filter((v) => v.frame >= (MISSING - 1) * FRAMES);
  console.log(`# missing segment: target 1.5 s, max latency ${Math.max(...around.map((v) => v.latency)).toFixed(2)} s after it, modes ${[...new Set(around.map((v) => v.mode))].join(',')}`);
  let s = await live(page);
  assert.ok(s.frame > 9 * FRAMES + 5, `played past the missing segment: frame ${s.frame}`);
  const missing = s.errors.filter((e) => e.includes(`seg-0000${MISSING}.json`));
  assert.equal(missing.length, 1, JSON.stringify(s.errors));
  assert.match(missing[0], /\[HTTP_404\]$/, 'reported once, without a repeat count');
  assert.deepEqual(s.rigs.sort(), ['A', 'B', 'ball'], 'playing the segment after the missing one');

  // 2. the producer pauses: the badge says the source is not updating, then recovers
  // (the badge is redrawn every few frames: wait for its text, not only for the mode)
  await page.waitForFunction(() => /^LIVE: source not updating for \d+ s$/.test(window.rigstreamViewer.live().badge), null, { timeout: 15000 });
  s = await live(page);
  assert.equal(s.mode, 'stalled');
  assert.ok(s.stalledFor >= 2);

  // 3. the manifest breaks for a while: one line with a count; the segment error stays visible
  fs.writeFileSync(path.join(dir, 'manifest.json'), '{"version": 1, "segments": [');
  await page.waitForFunction(() => window.rigstreamViewer.errors().some((e) => /^manifest: .*\(×[3-9]\d*\)$|^manifest: .*\(×\d{2,}\)$/.test(e)), null, { timeout: 20000 });
  s = await live(page);
  assert.equal(s.errors.filter((e) => e.startsWith('manifest:')).length, 1, JSON.stringify(s.errors));
  assert.equal(s.errors.filter((e) => e.includes(`seg-0000${MISSING}.json`)).length, 1, 'segment error still shown');

  // 4. the server restarts the game: frame 0 again, the same file names
  for (const f of fs.readdirSync(dir)) fs.rmSync(path.join(dir, f));
  publish(second, 4);
  publishEvery(second, 40);
  const restartedAt = Date.now();
  await page.waitForFunction(() => window.rigstreamViewer.state().rigs.some((r) => r.id === 'C'), null, { timeout: 10000 });
  console.log(`# restart followed after ${((Date.now() - restartedAt) / 1000).toFixed(1)} s`);
  await page.waitForFunction(() => window.rigstreamViewer.live().mode !== 'stalled', null, { timeout: 10000 });
  s = await live(page);
  assert.deepEqual(s.rigs, ['C']);
  assert.ok(s.frame < 16 * 15, `playing the new game: frame ${s.frame}`);
  assert.ok(s.errors.some((e) => e.startsWith('live stream restarted')), JSON.stringify(s.errors));
  assert.deepEqual(page.problems.filter((p) => !/Failed to load resource/.test(p)), []);
});
