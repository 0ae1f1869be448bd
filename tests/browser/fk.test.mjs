// The viewer's joints (window.rigstreamViewer.state(), read from the scene graph) agree with
// forward kinematics computed here from the natively decoded values (`rigstream dump`), across
// seeks, segment joins (interpolated), and rigs that appear or leave between segments.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import {
  tempDir, encodeSegment, dumpSegment, rawSegment, humanoidRig, ballRig, writeManifest, startServer,
  launchBrowser, openViewer, stateAt, fkAtFrame, maxDistance, humanoidFk, qnormalize,
} from './support.mjs';
// The model's default proportions are data of the model (not FK code): used for rigs without
// boneLen / boneOff.
import { DEFAULT_BONE_LENGTHS, DEFAULT_OFFSETS } from '../../web/three/skeleton.js';

const defaults = { lengths: DEFAULT_BONE_LENGTHS, offsets: DEFAULT_OFFSETS };
const TOLERANCE = 1e-4; // metres
let srv, browser, page, dumps;

// A generic rig: one rotation and two offsets, drawn as points.
function stickRig(id, start, end) {
  const loc = [], boneRot = [], boneOff = [];
  for (let f = start; f <= end; f++) { loc.push(f * 0.01, 0.5, -1); boneRot.push(0, 0, 0, 1); boneOff.push(0.2, 0, 0, 0, 0.3, 0); }
  return { id, type: 'stick', name: 'stick', startFrame: start, endFrame: end, numRot: 1, numOff: 2, numLen: 0, loc, boneRot, boneOff, boneLen: [] };
}

before(async () => {
  const data = tempDir();
  const dir = path.join(data, 'match');
  fs.mkdirSync(dir);
  const segments = [
    [0, 9, [humanoidRig('A', 0, 9, { withLengths: true, withOffsets: true }), humanoidRig('B', 0, 9, { type: 'athelete', withLengths: true, x: 2, seed: 7 }), ballRig('ball', 0, 9)]],
    [10, 19, [humanoidRig('A', 10, 19, { withLengths: true, withOffsets: true }), humanoidRig('B', 10, 15, { type: 'athelete', withLengths: true, x: 2, seed: 7 }),
      humanoidRig('C', 12, 19, { x: -2, seed: 9 }), ballRig('ball', 10, 19)]],
    [20, 29, [humanoidRig('A', 20, 29, { withLengths: true, withOffsets: true }), humanoidRig('C', 20, 29, { x: -2, seed: 9 }), ballRig('ball', 20, 29), stickRig('S', 20, 29)]],
  ];
  dumps = segments.map(([s, e, rigs], i) => {
    const file = encodeSegment(rawSegment(s, e, rigs), path.join(dir, `seg-${i}.json`));
    return dumpSegment(file);
  });
  writeManifest(path.join(dir, 'manifest.json'), { version: 1, type: 'recorded', fps: 30, endList: true,
    segments: segments.map(([s, e], i) => ({ uri: `seg-${i}.json`, startFrame: s, endFrame: e })) });
  srv = await startServer(data);
  browser = await launchBrowser();
  page = await openViewer(browser, srv.base, '/examples/data/match/manifest.json', 'autoplay=0');
});
after(async () => { await browser?.close(); await srv?.close(); });

// Expected joints of every rig present at integer `frame`, from the dumps.
function expectedAt(frame) {
  const out = new Map();
  for (const seg of dumps) for (const rig of seg.rigs) {
    if (frame < rig.startFrame || frame > rig.endFrame || out.has(rig.id)) continue;
    if (rig.numRot === 20 || rig.type === 'ball') out.set(rig.id, fkAtFrame(rig, frame, defaults));
    else {
      const k = frame - rig.startFrame;
      const root = rig.loc.slice(k * 3, k * 3 + 3);
      const points = [root];
      for (let o = 0; o < rig.numOff; o++) points.push(root.map((x, c) => x + rig.boneOff[(k * rig.numOff + o) * 3 + c]));
      out.set(rig.id, points);
    }
  }
  return out;
}

for (const frame of [0, 5, 9, 10, 12, 15, 16, 19, 20, 25, 29]) {
  test(`frame ${frame}: every rig's joints match forward kinematics within 1e-4 m`, async () => {
    const state = await stateAt(page, frame);
    assert.equal(state.frame, frame);
    const expected = expectedAt(frame);
    assert.deepEqual(state.rigs.map((r) => r.id).sort(), [...expected.keys()].sort());
    for (const rig of state.rigs) {
      const want = expected.get(rig.id);
      assert.equal(rig.joints.length, want.length, `${rig.id} joint count`);
      const d = maxDistance(rig.joints, want);
      assert.ok(d <= TOLERANCE, `${rig.id} at frame ${frame}: max joint error ${d} m`);
    }
  });
}

test('humanoid rigs report 20 joints whatever their type string', async () => {
  const state = await stateAt(page, 5);
  const b = state.rigs.find((r) => r.id === 'B');
  assert.equal(b.type, 'athelete');
  assert.equal(b.joints.length, 20);
});

// Between frames 9 (segment 0) and 10 (segment 1): slerp (shorter arc) and lerp across the join.
function slerp(a, b, t) {
  a = qnormalize(a); b = qnormalize(b);
  let dot = a.reduce((s, x, i) => s + x * b[i], 0);
  if (dot < 0) { b = b.map((x) => -x); dot = -dot; }
  if (dot > 0.9995) return qnormalize(a.map((x, i) => x + (b[i] - x) * t));
  const th = Math.acos(dot), s = Math.sin(th);
  return qnormalize(a.map((x, i) => (Math.sin((1 - t) * th) * x + Math.sin(t * th) * b[i]) / s));
}

test('frame 9.25 interpolates across the segment join (slerp + lerp)', async () => {
  const t = 0.25;
  const a = dumps[0].rigs.find((r) => r.id === 'A');
  const b = dumps[1].rigs.find((r) => r.id === 'A');
  const ka = 9 - a.startFrame, kb = 10 - b.startFrame;
  const quats = Array.from({ length: 20 }, (_, j) => slerp(a.boneRot.slice((ka * 20 + j) * 4, (ka * 20 + j) * 4 + 4), b.boneRot.slice((kb * 20 + j) * 4, (kb * 20 + j) * 4 + 4), t));
  const lerp = (x, y) => x.map((v, i) => v + (y[i] - v) * t);
  const loc = lerp(a.loc.slice(ka * 3, ka * 3 + 3), b.loc.slice(kb * 3, kb * 3 + 3));
  const offsets = [0, 1, 2, 3].map((o) => lerp(a.boneOff.slice((ka * 4 + o) * 3, (ka * 4 + o) * 3 + 3), b.boneOff.slice((kb * 4 + o) * 3, (kb * 4 + o) * 3 + 3)));
  const want = humanoidFk(quats, loc, a.boneLen, offsets, DEFAULT_OFFSETS);
  const state = await stateAt(page, 9 + t);
  const got = state.rigs.find((r) => r.id === 'A');
  const d = maxDistance(got.joints, want);
  assert.ok(d <= TOLERANCE, `max joint error ${d} m`);
  // the interpolated pose really is between the two frames, not a copy of either
  assert.ok(maxDistance(got.joints, fkAtFrame(a, 9, defaults)) > 1e-3);
  assert.ok(maxDistance(got.joints, fkAtFrame(b, 10, defaults)) > 1e-3);
});

test('a rig that leaves keeps no stale pose; one that appears mid-segment shows from its first frame', async () => {
  assert.ok(!(await stateAt(page, 16)).rigs.some((r) => r.id === 'B'));
  assert.ok(!(await stateAt(page, 11)).rigs.some((r) => r.id === 'C'));
  assert.ok((await stateAt(page, 12)).rigs.some((r) => r.id === 'C'));
  assert.ok((await stateAt(page, 3)).rigs.some((r) => r.id === 'B'));
});

test('the viewer reports no page or console errors', () => {
  assert.deepEqual(page.problems, []);
});

test('toAnimationClip: an AnimationMixer playing the clip reproduces forward kinematics', async () => {
  const frames = [0, 9, 14, 23];
  const joints = await page.evaluate(async (frames) => {
    const THREE = await import('/node_modules/three/build/three.module.js');
    const { toAnimationClip, createHumanoid } = await import('/web/three/index.js');
    const v = window.rigstreamViewer;
    for (const f of [0, 10, 20]) await v.seek(f); // every segment decoded
    const segments = v.player.timeline.entries.filter((e) => e.status === 'ready').map((e) => e.segment);
    const clip = toAnimationClip(segments, 'A', { startFrame: 0, endFrame: 29 });
    const rigA = segments[0].rigs.find((r) => r.id === 'A');
    const model = createHumanoid(rigA);
    const mixer = new THREE.AnimationMixer(model.object);
    mixer.clipAction(clip).play();
    const out = frames.map((f) => { mixer.setTime(f / 30); return model.jointPositions(); });
    const tracks = clip.tracks.length;
    const copied = clip.tracks.every((t) => !(t.values.buffer === rigA.boneRot.buffer || t.values.buffer === rigA.loc.buffer));
    model.dispose();
    return { out, tracks, duration: clip.duration, copied };
  }, frames);
  assert.equal(joints.tracks, 1 + 20 + 4);
  assert.ok(Math.abs(joints.duration - 29 / 30) < 1e-6);
  assert.equal(joints.copied, true);
  frames.forEach((f, i) => {
    const rig = dumps[Math.floor(f / 10)].rigs.find((r) => r.id === 'A');
    const d = maxDistance(joints.out[i], fkAtFrame(rig, f, defaults));
    assert.ok(d <= TOLERANCE, `frame ${f}: max joint error ${d} m`);
  });
});
