// Long recorded streams: the decoded-segment cache stays bounded while playing through many
// segments, the scrubber shows buffered ranges, and the frame-time probe with 23 rigs
// (22 humanoids + ball) in SwiftShader is printed (reported, not asserted).
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import { tempDir, encodeSegment, rawSegment, humanoidRig, ballRig, writeManifest, startServer, launchBrowser, openViewer } from './support.mjs';

const FRAMES = 10, SEGMENTS = 40, CACHE = 6;
let srv, browser;
before(async () => {
  const data = tempDir();
  const dir = path.join(data, 'long');
  fs.mkdirSync(dir);
  for (let i = 0; i < SEGMENTS; i++) {
    const s = i * FRAMES, e = s + FRAMES - 1;
    encodeSegment(rawSegment(s, e, [humanoidRig('A', s, e, { seed: i })]), path.join(dir, `seg-${i}.json`));
  }
  writeManifest(path.join(dir, 'manifest.json'), { version: 1, type: 'recorded', fps: 30, endList: true,
    segments: Array.from({ length: SEGMENTS }, (_, i) => ({ uri: `seg-${i}.json`, startFrame: i * FRAMES, endFrame: (i + 1) * FRAMES - 1 })) });

  const match = path.join(data, 'match');
  fs.mkdirSync(match);
  const rigs = (s, e) => [...Array.from({ length: 22 }, (_, k) => humanoidRig(`p${k}`, s, e, { x: (k % 11) * 3 - 15, seed: k + 1, withLengths: true })), ballRig('ball', s, e)];
  for (let i = 0; i < 3; i++) encodeSegment(rawSegment(i * 30, i * 30 + 29, rigs(i * 30, i * 30 + 29)), path.join(match, `seg-${i}.json`));
  writeManifest(path.join(match, 'manifest.json'), { version: 1, type: 'recorded', fps: 30, endList: true,
    segments: [0, 1, 2].map((i) => ({ uri: `seg-${i}.json`, startFrame: i * 30, endFrame: i * 30 + 29 })) });
  srv = await startServer(data);
  browser = await launchBrowser();
});
after(async () => { await browser?.close(); await srv?.close(); });

test(`playing ${SEGMENTS} segments keeps at most ${CACHE} decoded in memory`, async () => {
  const page = await openViewer(browser, srv.base, '/examples/data/long/manifest.json', `cache=${CACHE}&speed=4&loop=0`);
  let maxCached = 0, lastFrame = 0;
  while (lastFrame < SEGMENTS * FRAMES - 1) {
    const s = await page.evaluate(() => ({ cached: window.rigstreamViewer.cachedSegments(), frame: window.rigstreamViewer.state().frame, playing: window.rigstreamViewer.state().playing }));
    maxCached = Math.max(maxCached, s.cached);
    lastFrame = s.frame;
    if (!s.playing && s.frame < SEGMENTS * FRAMES - 1) assert.fail(`stopped at ${s.frame}`);
    await page.waitForTimeout(100);
  }
  assert.ok(maxCached <= CACHE, `cached ${maxCached}`);
  assert.ok(maxCached >= 2, 'segments were cached at all');
  const buffered = await page.evaluate(() => window.rigstreamViewer.buffered());
  const covered = buffered.reduce((n, [a, b]) => n + b - a + 1, 0);
  assert.ok(covered <= CACHE * FRAMES && covered > 0, JSON.stringify(buffered));
  assert.ok(await page.locator('#buffered div').count() >= 1, 'buffered ranges drawn on the scrubber');
  assert.deepEqual(page.problems, []);
  await page.close();
});

test('performance probe: 23 rigs in SwiftShader (reported, not asserted)', async () => {
  const page = await openViewer(browser, srv.base, '/examples/data/match/manifest.json', '');
  await page.waitForTimeout(4000);
  const stats = await page.evaluate(() => window.rigstreamViewer.stats());
  assert.equal(stats.rigs, 23);
  console.log(`# perf: ${stats.rigs} rigs, mean frame interval ${stats.frameMs.toFixed(1)} ms (${(1000 / stats.frameMs).toFixed(1)} fps), update+render CPU ${stats.cpuMs.toFixed(1)} ms over ${stats.frames} frames (960x600, SwiftShader)`);
  await page.close();
});
