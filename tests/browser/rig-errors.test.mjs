// The viewer's side of partially decoded segments: a segment that arrives with one rig missing
// and listed in `rigErrors` (what the decoder's partial mode reports: JSON path + code) shows
// that rig's error in the banner, once, while the segment's other rigs are drawn, and the rig
// is back in the segments that have it. The partial result is made in the page by wrapping the
// loader, so this checks the player and viewer path independently of the decoder.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import { tempDir, encodeSegment, rawSegment, humanoidRig, ballRig, writeManifest, startServer, launchBrowser, openViewer } from './support.mjs';

const SRC = '/examples/data/partial/manifest.json';
let srv, browser, page;
before(async () => {
  const data = tempDir();
  const dir = path.join(data, 'partial');
  fs.mkdirSync(dir);
  const ranges = [[0, 9], [10, 19], [20, 29]];
  ranges.forEach(([s, e], i) => encodeSegment(rawSegment(s, e, [humanoidRig('A', s, e), humanoidRig('B', s, e, { x: 2, seed: 4 }), ballRig('ball', s, e)]), path.join(dir, `seg-${i}.json`)));
  writeManifest(path.join(dir, 'manifest.json'), { version: 1, type: 'recorded', fps: 30, endList: true,
    segments: ranges.map(([s, e], i) => ({ uri: `seg-${i}.json`, startFrame: s, endFrame: e })) });
  srv = await startServer(data);
  browser = await launchBrowser();
  page = await openViewer(browser, srv.base, SRC, 'autoplay=0&loop=0');
});
after(async () => { await browser?.close(); await srv?.close(); });

test('a rig broken in one segment is reported with its path and code; the other rigs are drawn', async () => {
  const result = await page.evaluate(async (src) => {
    const v = window.rigstreamViewer;
    const loader = v.player.loader;
    const load = loader.loadAsync.bind(loader);
    loader.loadAsync = async (url, onProgress, request) => {
      const segment = await load(url, onProgress, request);
      if (!/seg-1\.json$/.test(url)) return segment;
      return { ...segment, rigs: segment.rigs.filter((r) => r.id !== 'B'),
        rigErrors: [{ id: 'B', path: 'rigs[1].boneRot', code: 'ZFP_TRUNCATED', message: 'rigs[1].boneRot: zfp stream truncated' }] };
    };
    await v.player.load(src);
    const ids = async (frame) => { await v.seek(frame); return v.state().rigs.map((r) => r.id).sort(); };
    const out = { at5: await ids(5), at15: await ids(15), at25: await ids(25) };
    await ids(15);                       // seen again: not reported twice
    out.errors = v.errors();
    out.banner = !document.getElementById('errors').hidden;
    return out;
  }, SRC);
  assert.deepEqual(result.at5, ['A', 'B', 'ball']);
  assert.deepEqual(result.at15, ['A', 'ball'], 'the broken rig only is missing');
  assert.deepEqual(result.at25, ['A', 'B', 'ball']);
  assert.deepEqual(result.errors, ['seg-1.json: rig B not shown in frames 10-19: rigs[1].boneRot: zfp stream truncated [ZFP_TRUNCATED]']);
  assert.equal(result.banner, true);
  assert.deepEqual(page.problems, []);
});
