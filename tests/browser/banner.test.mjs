// The viewer's error banner under a flood: a live stream's missing segment is reported, then the
// manifest gains 60 bad entries that every poll reports again. The banner keeps at most 50
// lines (the rest counted below them), repeats are counted on their line instead of added, and
// the segment error stays.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import { tempDir, encodeSegment, rawSegment, ballRig, writeManifest, startServer, launchBrowser, openViewer } from './support.mjs';

const FRAMES = 15;
let srv, browser, dir;
const entries = (count) => Array.from({ length: count }, (_, i) => ({ uri: `seg-${i}.json`, startFrame: i * FRAMES, endFrame: i * FRAMES + FRAMES - 1 }));
const bad = Array.from({ length: 60 }, (_, i) => ({ uri: `bad-${i}.json`, startFrame: 'x' }));

before(async () => {
  const data = tempDir();
  dir = path.join(data, 'live');
  fs.mkdirSync(dir);
  for (let i = 0; i < 6; i++) {
    if (i === 4) continue;                                   // listed, never there
    encodeSegment(rawSegment(i * FRAMES, i * FRAMES + FRAMES - 1, [ballRig('ball', i * FRAMES, i * FRAMES + FRAMES - 1)]), path.join(dir, `seg-${i}.json`));
  }
  writeManifest(path.join(dir, 'manifest.json'), { version: 1, type: 'live', fps: 30, endList: false, segments: entries(6) });
  srv = await startServer(data);
  browser = await launchBrowser();
});
after(async () => { await browser?.close(); await srv?.close(); });

test('a flood of manifest problems neither hides the segment error nor grows the banner', async () => {
  const page = await openViewer(browser, srv.base, '/examples/data/live/manifest.json', 'latency=1');
  await page.evaluate(() => window.rigstreamViewer.seek(4 * 15 + 2));   // the missing segment is fetched
  await page.waitForFunction(() => window.rigstreamViewer.errors().some((e) => e.includes('seg-4.json')), null, { timeout: 15000 });
  writeManifest(path.join(dir, 'manifest.json'), { version: 1, type: 'live', fps: 30, endList: false, segments: [...entries(6), ...bad] });
  // every poll reports the 60 problems again: wait until some line has been counted twice
  await page.waitForFunction(() => window.rigstreamViewer.errors().some((e) => /^manifest: .*\(×\d+\)$/.test(e)), null, { timeout: 20000 });
  const errors = await page.evaluate(() => window.rigstreamViewer.errors());
  assert.equal(errors.length, 50, 'at most 50 lines');
  assert.equal(await page.locator('#errors li').count(), 50);
  assert.equal(errors.filter((e) => e.includes('seg-4.json')).length, 1, `the segment error is still shown: ${errors.slice(0, 3)}`);
  assert.ok(errors.every((e) => e.includes('seg-4.json') || e.startsWith('manifest: segments[')), JSON.stringify(errors.slice(0, 5)));
  assert.equal(new Set(errors).size, errors.length, 'no line twice');
  assert.match(await page.locator('#errors-more').textContent(), /^\d+ more not shown$/, 'the rest is counted');
});
