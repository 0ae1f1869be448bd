// One skeleton: the three.js player's HumanoidModel, fed by the package's sampling kernel, puts
// every joint where the C++ pose maths (rig.pose(), compiled into the module) puts it, for rigs
// with and without their own bone lengths and offsets, at whole and fractional frames. Both
// sides take the default proportions from the C++ core (the generated constants), so a retyped
// or drifted table fails here.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { createDecoder, sampleRig, createPose, DEFAULT_BONE_LENGTHS, HUMANOID_JOINT_COUNT, HUMANOID_REST_ROTATIONS } from 'rigstream';
import * as THREE from 'three';
import { HumanoidModel, HumanoidBatch, boneLengthsOf } from 'rigstream/three';
import { tempDir, zfpCompress, random } from './helpers.mjs';

const FRAMES = 6;
const TOLERANCE = 1e-5;  // metres
let tmp;
let decoder;
let segment;

// A humanoid with random rotations; numOff/numLen choose which optional fields it carries.
function humanoid(rng, b64, id, numOff, numLen) {
  const rot = Array.from({ length: FRAMES * 80 }, () => rng.next() * 2 - 1);
  const loc = Array.from({ length: FRAMES * 3 }, () => rng.next() * 20 - 10);
  const rig = { id, type: 'humanoid', name: id, numRot: 20, numOff, numLen,
    loc: b64(loc, [3, FRAMES]), boneRot: b64(rot, [80, FRAMES]) };
  if (numOff) rig.boneOff = b64(Array.from({ length: FRAMES * numOff * 3 }, () => rng.next() * 0.4 - 0.2), [numOff * 3, FRAMES]);
  if (numLen) rig.boneLen = b64(Array.from({ length: numLen }, () => 0.05 + rng.next() * 0.4), [numLen]);
  return rig;
}

before(async () => {
  tmp = tempDir();
  decoder = await createDecoder();
  const rng = random(23);
  const b64 = (values, shape) => Buffer.from(zfpCompress(tmp.dir, values, shape, { accuracy: 1e-4 }).stream).toString('base64');
  segment = decoder.decode(JSON.stringify({
    version: '0.3.0', header: { startFrame: 50, endFrame: 50 + FRAMES - 1, fps: 30 },
    rigs: [
      humanoid(rng, b64, 'defaults', 0, 0),          // the model's own proportions
      humanoid(rng, b64, 'measured', 4, 20),         // lengths and offsets of its own
      humanoid(rng, b64, 'producer', 4, 24),         // numLen counting offsets too (24)
      humanoid(rng, b64, 'lengths-only', 0, 20),
      humanoid(rng, b64, 'offsets-only', 4, 0),
    ],
  }));
});
after(() => {
  segment.free();
  decoder.destroy();
  tmp.cleanup();
});

function largestDistance(a, b) {
  let worst = 0;
  for (let j = 0; j < HUMANOID_JOINT_COUNT; j++) {
    worst = Math.max(worst, Math.hypot(a[j * 3] - b[j][0], a[j * 3 + 1] - b[j][1], a[j * 3 + 2] - b[j][2]));
  }
  return worst;
}

test('player joints equal rig.pose() within 1e-5 m for rigs with and without boneLen/boneOff', () => {
  for (const rig of segment.rigs) {
    const model = new HumanoidModel(rig.copy());
    const pose = createPose(rig);
    for (const frame of [50, 51.25, 52.5, 53, 54.75, 55]) {
      sampleRig(rig, frame, pose);
      model.setPose(pose);
      const distance = largestDistance(rig.pose(frame).positions, model.jointPositions());
      assert.ok(distance < TOLERANCE, `${rig.id} at frame ${frame}: joints ${distance} m apart`);
    }
    model.dispose();
  }
});

test('the player sizes a rig by the core rule: its lengths when it has 20, the C++ defaults otherwise', () => {
  const byId = Object.fromEntries(segment.rigs.map((rig) => [rig.id, rig]));
  assert.deepEqual(boneLengthsOf(byId.defaults), [...DEFAULT_BONE_LENGTHS]);
  assert.deepEqual(boneLengthsOf(byId.measured), [...byId.measured.boneLen]);
  assert.deepEqual(boneLengthsOf(byId.producer), [...byId.producer.boneLen.subarray(0, 20)]);
  // The moved rig must actually differ from the defaults, or the agreement above proves little.
  const rest = new HumanoidModel(byId.measured.copy());
  assert.notDeepEqual(rest.lengths, [...DEFAULT_BONE_LENGTHS]);
  rest.dispose();
});

// --- the batched player: all humanoids in one HumanoidBatch (web/three/humanoid-batch.js)

const FRAMES_TO_CHECK = [50, 51.25, 52.5, 54.75, 55];

// Poses every rig of the segment at `frame` in one batch frame; returns the pose buffers.
function poseBatch(batch, handles, poses, frame, hidden = new Set()) {
  batch.beginFrame();
  segment.rigs.forEach((rig, r) => {
    sampleRig(rig, frame, poses[r]);
    handles[r].object.visible = !hidden.has(rig.id);
    handles[r].setPose(poses[r]);
  });
  batch.endFrame();
}

test('batched humanoids: every rig of one batch has its joints where rig.pose() puts them', () => {
  const batch = new HumanoidBatch(new THREE.Group());
  const handles = segment.rigs.map((rig) => batch.create(rig.copy()));
  const poses = segment.rigs.map((rig) => createPose(rig));
  for (const frame of FRAMES_TO_CHECK) {
    poseBatch(batch, handles, poses, frame);
    assert.equal(batch.count, segment.rigs.length);
    segment.rigs.forEach((rig, r) => {
      const distance = largestDistance(rig.pose(frame).positions, handles[r].jointPositions());
      assert.ok(distance < TOLERANCE, `${rig.id} at frame ${frame}: joints ${distance} m apart`);
    });
  }
  // a hidden rig is posed (state() reports it) but takes no instance
  poseBatch(batch, handles, poses, 53, new Set(['measured']));
  assert.equal(batch.count, segment.rigs.length - 1);
  const measured = segment.rigs.findIndex((rig) => rig.id === 'measured');
  assert.ok(largestDistance(segment.rigs[measured].pose(53).positions, handles[measured].jointPositions()) < TOLERANCE);
  batch.dispose();
});

// Vertex v of the batch's bone-space geometry posed from instance k's texture row, written here
// from the texture layout of docs/player.md ("Many rigs"), as the vertex shader does it.
const qrot = (q, v) => new THREE.Vector3(...v).applyQuaternion(new THREE.Quaternion(...q));
function batchVertex(batch, k, v, out) {
  const pos = batch.geometry.attributes.position, skin = batch.geometry.attributes.rigSkin;
  const [bone, other, relation, weight] = [0, 1, 2, 3].map((c) => skin.getComponent(v, c));
  const texel = (b, t) => Array.from(batch.boneData.subarray((k * 20 + b) * 12 + t * 4, (k * 20 + b) * 12 + t * 4 + 4));
  const s = relation === 3 ? 1 : texel(bone, 1)[3];
  const local = [pos.getX(v) * (bone === 19 ? s : 1), pos.getY(v) * s, pos.getZ(v) * (bone === 19 ? s : 1)];
  const placed = (b, l) => qrot(texel(b, 0), l).add(new THREE.Vector3(...texel(b, 1)));
  out.copy(placed(bone, local));
  if (relation === 1 || relation === 2) {
    const restQ = HUMANOID_REST_ROTATIONS[relation === 1 ? bone : other];
    const inOther = relation === 1
      ? qrot(restQ, local).add(new THREE.Vector3(...texel(bone, 2)))
      : qrot([-restQ[0], -restQ[1], -restQ[2], restQ[3]], new THREE.Vector3(...local).sub(new THREE.Vector3(...texel(other, 2))).toArray());
    out.lerp(placed(other, inOther.toArray()), weight);
  }
  return out;
}

test('batched humanoids: one shared bone-space geometry, posed from the bone texture, is each rig\'s own SkinnedMesh', () => {
  const batch = new HumanoidBatch(new THREE.Group());
  const handles = segment.rigs.map((rig) => batch.create(rig.copy()));
  const poses = segment.rigs.map((rig) => createPose(rig));
  // Rigs without offsets: their own mesh (built for their lengths, bound in their rest pose) is
  // what the batch must draw. (With offsets the own mesh is bound at the first frame's offsets.)
  const checked = ['defaults', 'lengths-only'];
  const models = Object.fromEntries(checked.map((id) => [id, new HumanoidModel(segment.rigs.find((r) => r.id === id).copy())]));
  assert.notDeepEqual(models['lengths-only'].lengths, [...DEFAULT_BONE_LENGTHS]);
  const expected = new THREE.Vector3(), got = new THREE.Vector3();
  for (const frame of [51.25, 54]) {
    poseBatch(batch, handles, poses, frame);
    for (const id of checked) {
      const r = segment.rigs.findIndex((rig) => rig.id === id);
      const model = models[id];
      model.setPose(poses[r]);
      model.object.updateMatrixWorld(true);
      const own = model.mesh.geometry.attributes.position;
      assert.equal(own.count, batch.geometry.attributes.position.count);
      let worst = 0;
      for (let v = 0; v < own.count; v++) {
        model.mesh.applyBoneTransform(v, expected.fromBufferAttribute(own, v));
        worst = Math.max(worst, batchVertex(batch, handles[r]._instance, v, got).distanceTo(expected));
      }
      assert.ok(worst < 1e-4, `${id} at frame ${frame}: skin vertices ${worst} m apart`);
    }
  }
  for (const model of Object.values(models)) model.dispose();
  batch.dispose();
});

test('batched humanoids: the batch grows past its first capacity and keeps every rig apart', () => {
  const batch = new HumanoidBatch(new THREE.Group(), { maxRigs: 100 });
  const first = batch.capacity;
  const rigs = Array.from({ length: first + 5 }, (_, i) => Object.assign(segment.rigs[i % segment.rigs.length].copy(), { id: `r${i}` }));
  const handles = rigs.map((rig) => batch.create(rig));
  assert.ok(batch.capacity > first && batch.capacity <= 128, `capacity ${batch.capacity}`);
  batch.beginFrame();
  rigs.forEach((rig, i) => { handles[i].object.visible = true; handles[i].setPose(sampleRig(rig, 50)); });
  batch.endFrame();
  assert.equal(batch.mesh.count, rigs.length);
  assert.equal(new Set(handles.map((h) => h._instance)).size, rigs.length);
  assert.equal(batch.texture.image.height, batch.capacity);
  // each instance's row holds its own rig: the pelvis position texel is the rig's loc
  rigs.forEach((rig, i) => {
    const at = handles[i]._instance * 20 * 12 + 4;
    assert.deepEqual([...batch.boneData.subarray(at, at + 3)], [...rig.loc.subarray(0, 3)], rig.id);
  });
  batch.dispose();
});
