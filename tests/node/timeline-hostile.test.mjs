// SegmentTimeline against hostile and broken streams, in Node with a fake fetch and loader
// (tests/node/timeline-fakes.mjs): overlapping entries beyond the cache, a live stream that
// restarts its frame numbers, a live segment that never appears, a manifest that stops being
// one, the end of a live stream, and a segment with one broken rig.
import { test, afterEach } from 'node:test';
import assert from 'node:assert/strict';
import { SegmentTimeline } from '../../web/three/index.js';
import { ORIGIN, fakeFetch, fakeLoader, manifestText, liveSegments, serveSegments, ballSegment, FakeEventSource, nextEvent, withTimeout, until } from './timeline-fakes.mjs';

const MANIFEST = `${ORIGIN}/live/manifest.json`;
let net;
const timelines = [];
afterEach(() => { for (const t of timelines.splice(0)) t.close(); net?.restore(); delete globalThis.EventSource; });

function timeline(loader, options = {}) {
  const t = new SegmentTimeline(loader, { pollSeconds: 60, ...options });  // tests drive refresh() themselves
  timelines.push(t);
  return t;
}

function collect(target, type) {
  const seen = [];
  target.addEventListener(type, (e) => seen.push(e.detail));
  return seen;
}

test('17 entries covering one frame: the frame settles and plays, and the limit is reported', async () => {
  const same = Array.from({ length: 17 }, (_, i) => [`dup-${i}.json`, 0, 29]);
  net = fakeFetch(new Map([['/live/manifest.json', manifestText(same, { type: 'recorded', endList: true })]]));
  const loader = fakeLoader();
  serveSegments(loader, same);
  const t = timeline(loader);
  const problems = collect(t, 'manifesterror');
  await t.open(MANIFEST);
  await withTimeout(t.ensure(0), 8000, 'frame 0 settled');
  assert.ok(t.rigsAt(0).has('ball'), 'frame 0 shows the rig');
  assert.ok(t.cachedCount <= t.maxCachedSegments);
  assert.equal(problems.length, 1, 'reported once');
  assert.match(problems[0].error.message, /cover frame 0/);
  // the segments played are a deterministic choice: the same ones on every run
  const used = t.entriesAt(0).map((e) => e.url.split('/').pop());
  assert.deepEqual(used, Array.from({ length: t.maxOverlap }, (_, i) => `dup-${17 - t.maxOverlap + i}.json`));
});

test('overlap beyond a small cache still settles (at most cache - 1 entries per frame)', async () => {
  const same = Array.from({ length: 6 }, (_, i) => [`dup-${i}.json`, 0, 29]);
  net = fakeFetch(new Map([['/live/manifest.json', manifestText([...same, ['next.json', 30, 59]], { type: 'recorded', endList: true })]]));
  const loader = fakeLoader();
  serveSegments(loader, [...same, ['next.json', 30, 59]]);
  const t = timeline(loader, { maxCachedSegments: 3 });
  await t.open(MANIFEST);
  await withTimeout(t.ensure(0), 8000, 'frame 0 settled');
  assert.ok(t.rigsAt(0).has('ball'));
  await withTimeout(t.ensure(40), 8000, 'frame 40 settled');
  assert.ok(t.rigsAt(40).has('ball'));
  assert.ok(t.cachedCount <= 3);
});

test('a live stream that restarts at frame 0 is followed (same segment names, no stale cache)', async () => {
  const before = liveSegments(10);
  net = fakeFetch(new Map([['/live/manifest.json', manifestText(before)]]));
  const loader = fakeLoader();
  serveSegments(loader, before);
  const t = timeline(loader);
  await t.open(MANIFEST);
  await withTimeout(t.ensure(280), 8000, 'old edge settled');
  assert.equal(t.endFrame, 299);
  // the server restarts: a new game, frame numbers from 0 again, under the same names
  const after = liveSegments(2);
  net.files.set('/live/manifest.json', manifestText(after));
  loader.segments.clear();
  serveSegments(loader, after, ['newball']);
  const restarted = nextEvent(t, 'restart');
  await t.refresh();
  const detail = (await restarted).detail;
  assert.equal(detail.previousEndFrame, 299);
  assert.equal(t.endFrame, 59, 'the new stream replaces the old one');
  assert.equal(t.entries.length, 2);
  await withTimeout(t.ensure(10), 8000, 'new stream settled');
  assert.ok(t.rigsAt(10).has('newball'), 'the new segment was decoded, not the old one');
  const refetch = loader.loads.filter((l) => l.path === '/live/seg-0.json');
  assert.equal(refetch[refetch.length - 1].cache, 'no-cache', 'a reused name is revalidated, not taken from the HTTP cache');
});

test('a live restart is also noticed by a changed stream id or a replaced segment', async () => {
  for (const [change, next] of [
    ['stream id', manifestText(liveSegments(11), { stream: 'game-2' })],
    ['replaced segment', manifestText([...liveSegments(9), ['seg-9.json', 900, 929]])],
  ]) {
    net = fakeFetch(new Map([['/live/manifest.json', manifestText(liveSegments(10), { stream: 'game-1' })]]));
    const loader = fakeLoader();
    serveSegments(loader, liveSegments(11));
    const t = timeline(loader);
    await t.open(MANIFEST);
    net.files.set('/live/manifest.json', next);
    const restarted = nextEvent(t, 'restart');
    await t.refresh();
    assert.ok((await restarted).detail.reason, change);
    net.restore();
  }
});

test('a growing or sliding live window is not a restart', async () => {
  net = fakeFetch(new Map([['/live/manifest.json', manifestText(liveSegments(10))]]));
  const loader = fakeLoader();
  serveSegments(loader, liveSegments(20));
  const t = timeline(loader);
  const restarts = collect(t, 'restart');
  await t.open(MANIFEST);
  net.files.set('/live/manifest.json', manifestText(liveSegments(8, 30, 5)));  // segments 5..12
  await t.refresh();
  net.files.set('/live/manifest.json', manifestText(liveSegments(8, 30, 5)));  // unchanged
  await t.refresh();
  assert.deepEqual(restarts, []);
  assert.equal(t.endFrame, 389);
});

test('a live segment that stays 404 is retried within half the target latency, reported once, then skipped', async () => {
  const segs = liveSegments(4);
  net = fakeFetch(new Map([['/live/manifest.json', manifestText(segs, { targetLatency: 3 })]]));
  const loader = fakeLoader();
  serveSegments(loader, segs.filter(([uri]) => uri !== 'seg-2.json'));
  const t = timeline(loader);
  const errors = collect(t, 'segmenterror');
  await t.open(MANIFEST);
  const schedule = t.retrySchedule();
  assert.ok(schedule.length >= 2, `some retries: ${schedule}`);
  assert.ok(schedule.reduce((a, b) => a + b, 0) <= 1.5 + 1e-9, `retries end within 1.5 s: ${schedule}`);
  const failed = nextEvent(t, 'segmenterror');
  t.update(60);
  await failed;
  await withTimeout(t.ensure(90), 8000, 'next segment');
  assert.ok(t.rigsAt(90).has('ball'), 'the next segment plays');
  assert.equal(errors.length, 1, 'reported once');
  assert.equal(errors[0].error.code, 'HTTP_404');
  assert.equal(loader.loads.filter((l) => l.path === '/live/seg-2.json').length, 1 + schedule.length);
  assert.ok(t.isSettled(75), 'the gap is settled: the playhead plays through it');
});

test('a player target latency bounds the retries too', async () => {
  net = fakeFetch(new Map([['/live/manifest.json', manifestText(liveSegments(2))]]));
  const t = timeline(fakeLoader(), { targetLatency: 1 });
  await t.open(MANIFEST);
  assert.ok(t.retrySchedule().reduce((a, b) => a + b, 0) <= 0.5 + 1e-9);
});

test('failed manifest polls back off, push refreshes too, and a good poll resets the delay', async () => {
  net = fakeFetch(new Map([['/live/manifest.json', manifestText(liveSegments(2))]]));
  const loader = fakeLoader();
  serveSegments(loader, liveSegments(4));
  const t = timeline(loader, { pollSeconds: 0.5 });
  const problems = collect(t, 'manifesterror');
  await t.open(MANIFEST);
  const base = t.pollDelaySeconds();
  net.files.set('/live/manifest.json', 'not a manifest');
  for (let i = 0; i < 4; i++) { t._nextRefreshAt = 0; await t.refresh(); }
  assert.equal(problems.length, 4);
  const backedOff = t.pollDelaySeconds();
  assert.ok(backedOff >= 4 * base, `delay grew: ${base} -> ${backedOff}`);
  assert.ok(backedOff <= 5, 'but stays a few seconds (a restarted server is found soon)');
  const fetches = net.requests.length;
  t.pushRefresh();                     // a push event during the back-off does not fetch
  await Promise.resolve();
  assert.equal(net.requests.length, fetches);
  net.files.set('/live/manifest.json', manifestText(liveSegments(3)));
  t._nextRefreshAt = 0;
  await t.refresh();
  assert.equal(t.pollDelaySeconds(), base);
});

test('a live stream that ends closes its push channel and reports it', async () => {
  globalThis.EventSource = FakeEventSource;
  net = fakeFetch(new Map([['/live/manifest.json', manifestText(liveSegments(2), { push: '/events' })]]));
  const loader = fakeLoader();
  serveSegments(loader, liveSegments(3));
  const t = timeline(loader);
  await t.open(MANIFEST);
  await until(() => t.pushConnected === true, 4000, 'push connected');
  net.files.set('/live/manifest.json', manifestText(liveSegments(3), { endList: true }));
  const ended = nextEvent(t, 'ended');
  await t.refresh();
  await ended;
  assert.equal(t.live, false);
  assert.equal(t.pushConnected, false);
  assert.equal(FakeEventSource.instances.at(-1).closed, true);
});

test('a segment with a broken rig keeps its other rigs and reports the rig once', async () => {
  net = fakeFetch(new Map([['/live/manifest.json', manifestText([['seg-0.json', 0, 29]], { type: 'recorded', endList: true })]]));
  const loader = fakeLoader();
  loader.segments.set('/live/seg-0.json', () => ballSegment(0, 29, ['a', 'b'], {
    errors: [{ id: 'c', path: 'rigs[2].boneRot', code: 'ZFP_TRUNCATED', message: 'rigs[2].boneRot: truncated zfp stream' }] }));
  const t = timeline(loader);
  const rigErrors = collect(t, 'rigerror');
  const segmentErrors = collect(t, 'segmenterror');
  await t.open(MANIFEST);
  await t.ensure(0);
  assert.deepEqual([...t.rigsAt(0).keys()].sort(), ['a', 'b']);
  assert.equal(segmentErrors.length, 0);
  assert.equal(rigErrors.length, 1);
  assert.equal(rigErrors[0].id, 'c');
  assert.equal(rigErrors[0].code, 'ZFP_TRUNCATED');
  assert.equal(rigErrors[0].path, 'rigs[2].boneRot');
  assert.match(rigErrors[0].url, /seg-0\.json$/);
});

test('the retry schedule uses its whole budget: the last try is at its end', async () => {
  net = fakeFetch(new Map([['/live/manifest.json', manifestText(liveSegments(2))]]));
  const t = timeline(fakeLoader(), { targetLatency: 1 });
  await t.open(MANIFEST);
  assert.deepEqual(t.retrySchedule(), [0.25, 0.25]);
  t.targetLatencyOption = 3;
  assert.deepEqual(t.retrySchedule(), [0.25, 0.5, 0.75]);
});

test('a live manifest at the 100 000 entry limit opens and refreshes', async () => {
  const many = liveSegments(100000, 1);
  net = fakeFetch(new Map([['/live/manifest.json', manifestText(many)]]));
  const t = timeline(fakeLoader());
  const problems = collect(t, 'manifesterror');
  await t.open(MANIFEST);
  await t.refresh();
  assert.equal(t.endFrame, 99999);
  assert.deepEqual(problems, []);
});

test('a segment with thousands of broken rigs reports 64 of them and a summary', async () => {
  net = fakeFetch(new Map([['/live/manifest.json', manifestText([['seg-0.json', 0, 29]], { type: 'recorded', endList: true })]]));
  const loader = fakeLoader();
  const broken = Array.from({ length: 5000 }, (_, i) => ({ id: `r${i}`, path: `rigs[${i + 1}]`, code: 'BASE64_INVALID', message: 'bad' }));
  loader.segments.set('/live/seg-0.json', () => ballSegment(0, 29, ['a'], { errors: [...broken, null, 7] }));
  const t = timeline(loader);
  const rigErrors = collect(t, 'rigerror');
  await t.open(MANIFEST);
  await t.ensure(0);
  assert.equal(rigErrors.length, 65);
  assert.equal(rigErrors[64].code, 'TOO_MANY_ERRORS');
  assert.match(rigErrors[64].message, /^4938 more broken rigs/);
  assert.ok(t.rigsAt(0).has('a'));
});
