// Player logic without a browser (Node, the real WASM decoder on the main thread): manifest
// validation, sampling maths, the live controller, and the segment timeline against a real
// rigstream server (prefetch window, bounded cache, missing segments).
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import { parseManifest, ManifestError, MAX_MANIFEST_SEGMENTS, liveControl, RigLoader, SegmentTimeline, toAnimationClip } from '../../web/three/index.js';
import { slerpQuat, normalizeQuat, createDecoder } from 'rigstream';
import { tempDir, encodeSegment, rawSegment, humanoidRig, writeManifest, startServer } from './support.mjs';

test('manifest: valid entries resolved against the manifest URL and sorted', () => {
  const m = parseManifest({ version: 1, type: 'live', fps: 25, endList: false, segments: [
    { uri: 'b.json', startFrame: 10, endFrame: 19 }, { uri: '/abs/a.json', startFrame: 0, endFrame: 9 },
    { uri: 'https://cdn.example/c.json', startFrame: 20, endFrame: 29 }] }, 'http://host/streams/m/manifest.json');
  assert.deepEqual(m.segments.map((s) => s.url), ['http://host/abs/a.json', 'http://host/streams/m/b.json', 'https://cdn.example/c.json']);
  assert.equal(m.live, true);
  assert.equal(m.fps, 25);
  assert.deepEqual(m.problems, []);
});

test('manifest: whole-manifest errors name the field', () => {
  const bad = [[null, '$'], [[], '$'], [{ version: 2, segments: [] }, 'version'], [{ version: '1', segments: [] }, 'version'],
    [{ version: 1, type: 'vod', segments: [] }, 'type'], [{ version: 1 }, 'segments'], [{ version: 1, fps: -1, segments: [] }, 'fps'],
    [{ version: 1, segments: { length: 1 } }, 'segments'], [{ version: 1, segments: new Array(MAX_MANIFEST_SEGMENTS + 1).fill(0) }, 'segments']];
  for (const [json, field] of bad) {
    assert.throws(() => parseManifest(json, 'http://h/'), (e) => e instanceof ManifestError && e.path === field && e.code === 'BAD_MANIFEST', JSON.stringify(json)?.slice(0, 60));
  }
});

test('manifest: bad entries are skipped with their JSON path', () => {
  const m = parseManifest({ version: 1, segments: [{ uri: 'ok.json', startFrame: 0, endFrame: 9 }, 7, { uri: '', startFrame: 0, endFrame: 1 },
    { uri: 'x', startFrame: 1.5, endFrame: 3 }, { uri: 'y', startFrame: 5, endFrame: 4 }, { uri: 'z', startFrame: 0, endFrame: 2 ** 40 }, { uri: 'http://[bad', startFrame: 0, endFrame: 1 }] }, 'http://h/');
  assert.equal(m.segments.length, 1);
  assert.deepEqual(m.problems.map((p) => p.path), ['segments[1]', 'segments[2].uri', 'segments[3].startFrame', 'segments[4].endFrame', 'segments[5].endFrame', 'segments[6].uri']);
  assert.equal(m.type, 'recorded');
  assert.equal(m.endList, true);
});

test('slerp takes the shorter arc (q and -q are one rotation) and normalises', () => {
  const out = new Float64Array(4);
  const s = Math.SQRT1_2;
  // rotZ(0) to -(rotZ(90°)): halfway must be rotZ(45°) up to sign, not a 135° turn
  slerpQuat([0, 0, 0, 2], 0, [0, 0, -s, -s], 0, 0.5, out, 0);
  const half = Math.sin(Math.PI / 8);
  assert.ok(Math.abs(Math.abs(out[2]) - half) < 1e-12 && Math.abs(Math.abs(out[3]) - Math.cos(Math.PI / 8)) < 1e-12, String(out));
  assert.ok(Math.abs(Math.hypot(...out) - 1) < 1e-12);
  normalizeQuat([NaN, 0, 0, 1], 0, out, 0);
  assert.deepEqual([...out], [0, 0, 0, 1]);
  normalizeQuat([0, 0, 0, 0], 0, out, 0);
  assert.deepEqual([...out], [0, 0, 0, 1]);
});

test('live controller: jump, buffering, catch-up, slow-down, steady', () => {
  assert.deepEqual(liveControl(20, 5, 3), { rate: 1, mode: 'jumped' });
  assert.deepEqual(liveControl(12.9, 5, 3), { rate: 1.25, mode: 'catching-up' });
  assert.deepEqual(liveControl(3, 0, 3), { rate: 1, mode: 'buffering' });
  assert.deepEqual(liveControl(3, 2, 3, true), { rate: 1, mode: 'buffering' });
  assert.deepEqual(liveControl(4.1, 2, 3), { rate: 1.25, mode: 'catching-up' });
  assert.deepEqual(liveControl(3.9, 2, 3), { rate: 1, mode: 'live' });
  assert.deepEqual(liveControl(1.7, 1, 3), { rate: 0.9, mode: 'slowing' });
  assert.deepEqual(liveControl(41, 1, 10), { rate: 1.25, mode: 'catching-up' });
  assert.deepEqual(liveControl(51, 1, 10), { rate: 1, mode: 'jumped' });
});

let srv;
before(async () => {
  const data = tempDir();
  const dir = path.join(data, 's');
  fs.mkdirSync(dir);
  for (let i = 0; i < 12; i++) {
    if (i === 5) continue; // missing
    encodeSegment(rawSegment(i * 10, i * 10 + 9, [humanoidRig('A', i * 10, i * 10 + 9)]), path.join(dir, `seg-${i}.json`));
  }
  writeManifest(path.join(dir, 'manifest.json'), { version: 1, type: 'recorded', fps: 30, endList: true,
    segments: Array.from({ length: 12 }, (_, i) => ({ uri: `seg-${i}.json`, startFrame: i * 10, endFrame: i * 10 + 9 })) });
  srv = await startServer(data);
  srv.dataDir = data;
});
after(() => srv.close());

test('timeline: prefetches ahead, keeps the cache bounded, reports a missing segment once', async () => {
  const loader = new RigLoader(undefined, { worker: false });
  const timeline = new SegmentTimeline(loader, { maxCachedSegments: 4, aheadSeconds: 1, behindSeconds: 0 });
  const errors = [];
  timeline.addEventListener('segmenterror', (e) => errors.push(e.detail));
  assert.deepEqual(await timeline.open(`${srv.base}/examples/data/s/manifest.json`), { kind: 'manifest', type: 'recorded' });
  assert.equal(timeline.startFrame, 0);
  assert.equal(timeline.endFrame, 119);
  let maxCached = 0;
  for (let f = 0; f < 120; f += 5) {
    await timeline.ensure(f);
    maxCached = Math.max(maxCached, timeline.cachedCount);
    const hit = timeline.lookup('A', f);
    if (f >= 50 && f <= 59) assert.equal(hit, null, `frame ${f} is in the missing segment`);
    else assert.equal(hit.index, f % 10, `frame ${f}`);
  }
  assert.ok(maxCached <= 4, `cached ${maxCached}`);
  assert.equal(errors.length, 1);
  assert.equal(errors[0].error.code, 'HTTP_404');
  assert.match(errors[0].url, /seg-5\.json$/);
  // the window ahead was prefetched: frames just ahead of the last position are decoded
  assert.ok(timeline.bufferedRanges().some(([a, b]) => a <= 115 && b >= 119));
  timeline.close();
  loader.dispose();
});

test('timeline: evicted segments go back to the decoder, detached; later segments reuse their buffers, values exact', async () => {
  // Segments of two rigs and of one in turn, so that released buffers of two sizes wait together.
  const dir = path.join(srv.dataDir, 'sizes');
  fs.mkdirSync(dir);
  const rigsOf = (i) => (i % 2 ? ['A'] : ['A', 'B']).map((id) => humanoidRig(id, i * 10, i * 10 + 9));
  for (let i = 0; i < 12; i++) encodeSegment(rawSegment(i * 10, i * 10 + 9, rigsOf(i)), path.join(dir, `seg-${i}.json`));
  writeManifest(path.join(dir, 'manifest.json'), { version: 1, type: 'recorded', fps: 30, endList: true,
    segments: Array.from({ length: 12 }, (_, i) => ({ uri: `seg-${i}.json`, startFrame: i * 10, endFrame: i * 10 + 9 })) });
  const decoder = await createDecoder();
  const reference = await createDecoder();
  const released = [];
  const spy = {
    decode: (bytes, options) => decoder.decode(bytes, options),
    release: (arrays) => { released.push(arrays); decoder.release(arrays); },
  };
  const walk = async (options) => {
    const loader = new RigLoader(undefined, { decoder: spy });
    const timeline = new SegmentTimeline(loader, { maxCachedSegments: 3, aheadSeconds: 1, behindSeconds: 0, ...options });
    const loaded = [];
    const floatsOf = (segment) => segment.rigs.reduce((n, r) => n + r.loc.length + r.boneRot.length + r.boneOff.length + r.boneLen.length, 0);
    timeline.addEventListener('segmentloaded', (e) => loaded.push({ floats: floatsOf(e.detail.segment), bytes: e.detail.segment.buffer.byteLength }));
    await timeline.open(`${srv.base}/examples/data/sizes/manifest.json`);
    const expected = (f) => reference.decodeEach([fs.readFileSync(path.join(dir, `seg-${Math.floor(f / 10)}.json`))],
      (segment) => Array.from(segment.rigs[0].boneRot.subarray((f % 10) * 80, (f % 10) * 80 + 80)))[0];
    for (let f = 0; f < 120; f += 3) {
      await timeline.ensure(f);
      const hit = timeline.lookup('A', f);
      assert.deepEqual(Array.from(hit.rig.boneRot.subarray(hit.index * 80, hit.index * 80 + 80)), expected(f), `frame ${f}`);
    }
    await new Promise((resolve) => setTimeout(resolve, 0));  // the loader releases once its decoder promise settles
    const cached = timeline.entries.filter((e) => e.segment).map((e) => e.segment);
    return { timeline, loader, loaded, cached };
  };

  const { timeline, loader, loaded, cached } = await walk({});
  assert.ok(released.length >= 6, `${released.length} segments released`);
  for (const arrays of released) assert.equal(arrays.rigs[0].boneRot.length, 0, 'a released segment is detached');
  assert.ok(loaded.every((l) => l.bytes === l.floats * 4), 'every copy got a buffer of its own size (the best fit)');
  assert.ok(decoder.spareBuffers < Math.min(4, released.length), `${decoder.spareBuffers} of ${released.length} released buffers still unused: later copies took the others`);
  assert.ok(cached.every((segment) => segment.rigs[0].boneRot.length === 20 * 4 * 10), 'cached segments are intact');
  assert.throws(() => toAnimationClip(released[0], 'A'), /toAnimationClip: rig "A" .*released or evicted/, 'a detached segment is refused, not turned into NaN');
  timeline.close();
  await new Promise((resolve) => setTimeout(resolve, 0));
  for (const segment of cached) assert.equal(segment.rigs[0].boneRot.length, 0, 'close() releases the cached segments');
  loader.dispose();

  released.length = 0;
  const kept = await walk({ releaseSegments: false });
  assert.equal(released.length, 0, 'releaseSegments: false hands nothing back');
  kept.timeline.close();
  kept.loader.dispose();
  decoder.destroy();
  reference.destroy();
});

test('timeline (live): a segment listed before it is uploaded is retried, not reported missing', async () => {
  const dir = path.join(srv.dataDir, 'late');
  fs.mkdirSync(dir);
  fs.copyFileSync(path.join(srv.dataDir, 's', 'seg-0.json'), path.join(dir, 'a.json'));
  writeManifest(path.join(dir, 'manifest.json'), { version: 1, type: 'live', fps: 30, endList: false,
    segments: [{ uri: 'a.json', startFrame: 0, endFrame: 9 }, { uri: 'b.json', startFrame: 10, endFrame: 19 }] });
  const loader = new RigLoader(undefined, { worker: false });
  const timeline = new SegmentTimeline(loader, { pollSeconds: 30, push: false });
  const errors = [];
  timeline.addEventListener('segmenterror', (e) => errors.push(e.detail));
  await timeline.open(`${srv.base}/examples/data/late/manifest.json`);
  assert.equal(timeline.live, true);
  await timeline.ensure(0);
  const loaded = new Promise((resolve) => timeline.addEventListener('segmentloaded', (e) => { if (/b\.json$/.test(e.detail.url)) resolve(); }));
  timeline.update(12);                                   // b.json: 404 for now
  setTimeout(() => fs.copyFileSync(path.join(srv.dataDir, 's', 'seg-1.json'), path.join(dir, 'b.json')), 300);
  await loaded;
  assert.equal(timeline.lookup('A', 12).index, 2);
  assert.deepEqual(errors, []);
  timeline.close();
  loader.dispose();
});

test('loader: limits are checked at construction, with the loader named', () => {
  assert.throws(() => new RigLoader(undefined, { limits: { maxFrame: 5 } }),
    (e) => e instanceof TypeError && /^RigLoader: unknown limit maxFrame \(known: maxInputBytes,/.test(e.message));
  for (const bad of [-1, 1.5, '5', null, 2 ** 53]) {
    assert.throws(() => new RigLoader(undefined, { limits: { maxRigs: bad } }),
      (e) => e instanceof TypeError && e.message.startsWith('RigLoader: limits.maxRigs must be a non-negative integer'), String(bad));
  }
  assert.throws(() => new RigLoader(undefined, { limits: 7 }), /RigLoader: options.limits must be an object/);
  assert.deepEqual(new RigLoader(undefined, { worker: false }).limits, {});
});

test('loader: decoder limits reach the decoder; loaders with other limits are unaffected', async () => {
  const bytes = fs.readFileSync(path.join(srv.dataDir, 's', 'seg-0.json'));   // 10 frames, 1 rig
  const strict = new RigLoader(undefined, { worker: false, limits: { maxFrames: 9 } });
  await assert.rejects(strict.parseAsync(bytes.slice()), (e) => e.name === 'RigLoadError' && e.code === 'LIMIT_EXCEEDED'
    && e.message.startsWith('RigLoader: ') && /9/.test(e.message));
  const exact = new RigLoader(undefined, { worker: false, limits: { maxFrames: 10, maxRigs: 1 } });
  assert.equal((await exact.parseAsync(bytes.slice())).rigs[0].frameCount, 10);
  const defaults = new RigLoader(undefined, { worker: false });
  assert.equal((await defaults.parseAsync(bytes.slice())).rigs.length, 1);
  await assert.rejects(strict.parseAsync(bytes.slice()), (e) => e.code === 'LIMIT_EXCEEDED');   // still strict
  const tinyInput = new RigLoader(undefined, { worker: false, limits: { maxInputBytes: 100 } });
  await assert.rejects(tinyInput.parseAsync(bytes.slice()), (e) => e.code === 'INPUT_TOO_LARGE');
});

test('loader: maxInputBytes also caps the fetched body, with or without onProgress', async () => {
  const url = `${srv.base}/examples/data/s/seg-0.json`;
  const size = fs.statSync(path.join(srv.dataDir, 's', 'seg-0.json')).size;
  const load = (loader, onProgress) => new Promise((resolve, reject) => loader.load(url, resolve, onProgress, reject));
  for (const onProgress of [undefined, () => {}]) {
    const small = new RigLoader(undefined, { worker: false, limits: { maxInputBytes: size - 1 } });
    assert.equal(small.maxSegmentBytes, size - 1);
    await assert.rejects(load(small, onProgress), (e) => e.code === 'TOO_LARGE' && e.url === url
      && e.message === `RigLoader: ${url}: larger than ${size - 1} bytes`);
    const fits = new RigLoader(undefined, { worker: false, limits: { maxInputBytes: size } });
    assert.equal((await load(fits, onProgress)).rigs[0].id, 'A');
  }
});

test('timeline: fetch errors of the opened URL name the timeline; the loader cap applies', async () => {
  const missing = `${srv.base}/examples/data/s/nothing.json`;
  const timeline = new SegmentTimeline(new RigLoader(undefined, { worker: false }));
  await assert.rejects(timeline.open(missing), (e) => e.name === 'RigLoadError' && e.code === 'HTTP_404'
    && e.message === `SegmentTimeline: HTTP 404 Not Found for ${missing}` && e.url === missing);
  const capped = new SegmentTimeline(new RigLoader(undefined, { worker: false, limits: { maxInputBytes: 64 } }));
  await assert.rejects(capped.open(`${srv.base}/examples/data/s/manifest.json`), (e) => e.code === 'TOO_LARGE' && e.message.startsWith('SegmentTimeline: '));
  timeline.close();
  capped.close();
});
