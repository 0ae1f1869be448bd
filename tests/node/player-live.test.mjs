// RigPlayer's live states in Node (three.js without rendering, fake fetch and loader from
// tests/node/timeline-fakes.mjs): a source that stops updating is reported as stalled and
// recovers, an ended stream is reported as ended, a restarted stream moves the playhead to the
// new game, and a skipped segment is jumped over instead of crawled through.
import { test, afterEach } from 'node:test';
import assert from 'node:assert/strict';
import { RigPlayer } from '../../web/three/index.js';
import { ORIGIN, fakeFetch, fakeLoader, manifestText, liveSegments, serveSegments, nextEvent, sleep, until } from './timeline-fakes.mjs';

const MANIFEST = `${ORIGIN}/live/manifest.json`;
let net;
const players = [];
afterEach(() => { for (const p of players.splice(0)) p.dispose(); net?.restore(); });

async function livePlayer(segments, { fields = {}, options = {}, missing = [] } = {}) {
  net = fakeFetch(new Map([['/live/manifest.json', manifestText(segments, fields)]]));
  const loader = fakeLoader();
  serveSegments(loader, liveSegments(40).filter(([uri]) => !missing.includes(uri)));
  const player = new RigPlayer({ loader, timeline: { pollSeconds: 60, push: false }, ...options });
  players.push(player);
  await player.load(MANIFEST);
  player.play();
  return { player, loader };
}

// Runs the player's frame loop for `ms` of wall time (or until `stop()`), 50 ms a frame.
async function run(player, ms, stop = () => false) {
  const end = Date.now() + ms;
  let last = performance.now();
  while (Date.now() < end && !stop()) {
    await sleep(50);
    const now = performance.now();
    player.update((now - last) / 1000);
    last = now;
  }
}

test('a live source that stops updating is reported as stalled, and recovers when it resumes', async () => {
  const { player } = await livePlayer(liveSegments(6), { options: { staleSeconds: 0.4 } });
  const events = [];
  for (const type of ['sourcestalled', 'sourceresumed']) player.addEventListener(type, (e) => events.push([type, e.detail.seconds]));
  assert.equal(player.staleSeconds, 0.4);
  await run(player, 8000, () => player.liveState.mode === 'stalled');
  assert.equal(player.liveState.mode, 'stalled');
  assert.ok(player.liveState.stalledFor >= 0.4);
  assert.deepEqual(events.map((e) => e[0]), ['sourcestalled']);
  net.files.set('/live/manifest.json', manifestText(liveSegments(8)));
  await player.timeline.refresh();
  await run(player, 200);
  assert.notEqual(player.liveState.mode, 'stalled');
  assert.equal(player.liveState.stalledFor, 0);
  assert.deepEqual(events.map((e) => e[0]), ['sourcestalled', 'sourceresumed']);
});

test('the default stall time is a few segments, at least 6 s', async () => {
  const { player } = await livePlayer(liveSegments(4));
  assert.equal(player.staleSeconds, 6);
});

test('an ended live stream reports ended, not its old live mode', async () => {
  const { player } = await livePlayer(liveSegments(4));
  await run(player, 200);
  assert.equal(player.liveState.live, true);
  net.files.set('/live/manifest.json', manifestText(liveSegments(5), { endList: true }));
  await player.timeline.refresh();
  await run(player, 100);
  assert.equal(player.isLive, false);
  assert.equal(player.liveState.live, false);
  assert.equal(player.liveState.mode, 'ended');
  assert.ok(player.liveState.latency >= 0 && player.liveState.latency <= (149 - player.frame) / 30 + 1e-9, 'latency: what is left to play');
});

test('a restarted live stream moves the playhead to the new game', async () => {
  const { player } = await livePlayer(liveSegments(12));
  await run(player, 150);
  assert.ok(player.frame > 200, `near the old edge: ${player.frame}`);
  net.files.set('/live/manifest.json', manifestText(liveSegments(3)));
  const restarted = nextEvent(player, 'restart');
  await player.timeline.refresh();
  await restarted;
  assert.ok(player.frame <= 89, `playhead in the new stream: ${player.frame}`);
  await player.timeline.ensure(Math.floor(player.frame));
  await run(player, 150);
  assert.ok(player.state().rigs.length > 0, 'rigs of the new stream shown');
});

test('behind the target in a skipped (404) segment, the playhead jumps to the next segment', async () => {
  const missing = ['seg-2.json', 'seg-3.json', 'seg-4.json', 'seg-5.json'];
  const { player } = await livePlayer(liveSegments(8), { missing, fields: { targetLatency: 1 }, options: { timeline: { pollSeconds: 60, push: false, retrySeconds: 0 } } });
  player.frame = 61;                     // in the gap, 6 s behind the edge (239)
  await player.timeline.ensure(61);
  await until(() => player.timeline.entries.filter((e) => e.status === 'error').length === 4, 8000, 'the missing segments failed');
  player.update(0.05);
  assert.ok(player.frame >= 180, `jumped over the gap: ${player.frame}`);
  assert.ok(player.frame <= 239 - 30 + 2, 'not past the target latency');
});
