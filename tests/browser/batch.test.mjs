// Many rigs through the batched humanoid path (docs/player.md, "Many rigs"): 40 humanoids drawn
// as one InstancedMesh keep every joint where independent forward kinematics puts it, the draw
// calls stay the same from 4 rigs to 40 while the triangles grow, hidden rigs are not drawn but
// still reported, and only the nearest rigs (and the followed one) get a label.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import path from 'node:path';
import fs from 'node:fs';
import {
  tempDir, encodeSegment, dumpSegment, rawSegment, humanoidRig, ballRig, writeManifest, startServer,
  launchBrowser, openViewer, stateAt, fkAtFrame, maxDistance,
} from './support.mjs';
import { DEFAULT_BONE_LENGTHS, DEFAULT_OFFSETS } from '../../web/three/skeleton.js';

const defaults = { lengths: DEFAULT_BONE_LENGTHS, offsets: DEFAULT_OFFSETS };
const TOLERANCE = 1e-4; // metres
const FEW = 4, MANY = 40, LABELS = 5;
let srv, browser, page, dumps;

// Humanoid i: spread along x, every third with its own lengths, every fourth with offsets.
const humanoid = (i, start, end) => humanoidRig(`H${i}`, start, end,
  { seed: 11 + i, x: i * 0.9 - 18, withLengths: i % 3 === 0, withOffsets: i % 4 === 0 });

before(async () => {
  const data = tempDir();
  const dir = path.join(data, 'crowd');
  fs.mkdirSync(dir);
  const segments = [
    [0, 9, [...Array.from({ length: FEW }, (_, i) => humanoid(i, 0, 9)), ballRig('ball', 0, 9)]],
    [10, 19, [...Array.from({ length: MANY }, (_, i) => humanoid(i, 10, 19)), ballRig('ball', 10, 19)]],
  ];
  dumps = segments.map(([s, e, rigs], i) => dumpSegment(encodeSegment(rawSegment(s, e, rigs), path.join(dir, `seg-${i}.json`))));
  writeManifest(path.join(dir, 'manifest.json'), { version: 1, type: 'recorded', fps: 30, endList: true,
    segments: segments.map(([s, e], i) => ({ uri: `seg-${i}.json`, startFrame: s, endFrame: e })) });
  srv = await startServer(data);
  browser = await launchBrowser();
  page = await openViewer(browser, srv.base, '/examples/data/crowd/manifest.json', `autoplay=0&labels=${LABELS}`);
});
after(async () => { await browser?.close(); await srv?.close(); });

// What the renderer did for a frame drawn after seeking to `frame`.
async function renderedAt(frame) {
  await stateAt(page, frame);
  return page.evaluate(async () => {
    await new Promise((resolve) => requestAnimationFrame(() => requestAnimationFrame(resolve)));
    return window.rigstreamViewer.renderInfo();
  });
}

for (const frame of [5, 12, 15.5, 19]) {
  test(`frame ${frame}: every batched humanoid's joints match forward kinematics`, async () => {
    const state = await stateAt(page, frame);
    const whole = Math.floor(frame);
    const seg = dumps[whole < 10 ? 0 : 1];
    const humanoids = state.rigs.filter((r) => r.kind === 'humanoid');
    assert.equal(humanoids.length, whole < 10 ? FEW : MANY);
    if (frame !== whole) return;  // fractional frames: fk.test checks interpolation
    for (const rig of humanoids) {
      const d = maxDistance(rig.joints, fkAtFrame(seg.rigs.find((r) => r.id === rig.id), frame, defaults));
      assert.ok(d <= TOLERANCE, `${rig.id} at frame ${frame}: max joint error ${d} m`);
    }
  });
}

test('one batch: draw calls do not grow from 4 to 40 humanoids, triangles do', async () => {
  const few = await renderedAt(5);
  const many = await renderedAt(15);
  assert.equal(many.calls, few.calls, `draw calls ${few.calls} with ${FEW} humanoids, ${many.calls} with ${MANY}`);
  assert.ok(many.calls <= 8, `${many.calls} draw calls`);
  const perRig = (many.triangles - few.triangles) / (MANY - FEW);
  assert.ok(perRig > 500, `${perRig} triangles per humanoid`);
  const batch = await page.evaluate(() => {
    const b = window.rigstreamViewer.player.humanoids;
    return { count: b.count, meshes: b.parent.children.filter((c) => c.isInstancedMesh).length };
  });
  assert.deepEqual(batch, { count: MANY, meshes: 1 });
});

test('hidden rigs are not drawn but are still posed and reported', async () => {
  const all = await renderedAt(15);
  const few = await renderedAt(5);
  const perRig = (all.triangles - few.triangles) / (MANY - FEW);
  const hidden = ['H1', 'H2', 'H3', 'H7', 'H8'];
  await page.evaluate((ids) => { for (const id of ids) window.rigstreamViewer.player.setRigHidden(id, true); }, hidden);
  const someHidden = await renderedAt(15);
  assert.equal(someHidden.calls, all.calls);
  assert.ok(Math.abs(all.triangles - someHidden.triangles - hidden.length * perRig) < 1, `${all.triangles} -> ${someHidden.triangles}`);
  const state = await stateAt(page, 16);
  for (const id of hidden) {
    const rig = state.rigs.find((r) => r.id === id);
    assert.ok(rig, `${id} reported`);
    assert.ok(maxDistance(rig.joints, fkAtFrame(dumps[1].rigs.find((r) => r.id === id), 16, defaults)) <= TOLERANCE, `${id} posed`);
  }
  await page.evaluate((ids) => { for (const id of ids) window.rigstreamViewer.player.setRigHidden(id, false); }, hidden);
  assert.equal((await renderedAt(15)).triangles, all.triangles);
});

// The rig ids the viewer labels, and the LABELS nearest the camera by label anchor.
async function labelsAndNearest() {
  return page.evaluate(async (count) => {
    const THREE = await import('/node_modules/three/build/three.module.js');
    await new Promise((resolve) => requestAnimationFrame(() => requestAnimationFrame(resolve)));
    const v = window.rigstreamViewer;
    const camera = new THREE.Vector3(...v.cameraPosition());
    const anchor = new THREE.Vector3();
    const byDistance = [...v.player.models].filter(([, m]) => m.object.visible)
      .map(([id, m]) => [id, m.labelAnchor(anchor).distanceTo(camera)]).sort((a, b) => a[1] - b[1]);
    return { labelled: v.labelled().sort(), nearest: byDistance.slice(0, count).map(([id]) => id).sort(), farthest: byDistance.at(-1)[0] };
  }, LABELS);
}

test('labels: only the rigs nearest the camera, plus the followed one', async () => {
  await stateAt(page, 15);
  await page.evaluate(() => window.rigstreamViewer.view([-14, 3, 6], [-14, 1, 0]));
  const near = await labelsAndNearest();
  assert.equal(near.labelled.length, LABELS);
  assert.deepEqual(near.labelled, near.nearest);
  const labelNodes = await page.evaluate(() => [...document.querySelectorAll('.rig-label')].filter((e) => e.style.display !== 'none').length);
  assert.equal(labelNodes, LABELS, 'label elements shown');
  await page.selectOption('#camera-mode', near.farthest);
  const followed = await labelsAndNearest();
  assert.equal(followed.labelled.length, LABELS + 1);
  assert.ok(followed.labelled.includes(near.farthest), 'the followed rig has a label');
  await page.selectOption('#camera-mode', 'orbit');
});

test('the viewer reports no page or console errors', () => {
  assert.deepEqual(page.problems, []);
});
