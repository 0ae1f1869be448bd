// rig.pose(): the C++ pose maths compiled into the module, against forward kinematics written
// here from docs/skeleton.md (W_i = W_parent * R_i * q_i; children along +Y of the
// parent's bone; hips and shoulders from boneOff).
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { createDecoder, sampleRig, RigDecodeError, SegmentFreedError } from 'rigstream';
import { tempDir, zfpCompress, random, ballSegment } from './helpers.mjs';

const PARENTS = [-1, 0, 1, 2, 3, 0, 5, 6, 7, 0, 9, 10, 11, 12, 13, 11, 15, 16, 11, 18];
const mul = (a, b) => [
  a[3] * b[0] + a[0] * b[3] + a[1] * b[2] - a[2] * b[1],
  a[3] * b[1] - a[0] * b[2] + a[1] * b[3] + a[2] * b[0],
  a[3] * b[2] + a[0] * b[1] - a[1] * b[0] + a[2] * b[3],
  a[3] * b[3] - a[0] * b[0] - a[1] * b[1] - a[2] * b[2],
];
const axisAngle = (axis, angle) => [...axis.map((v) => v * Math.sin(angle / 2)), Math.cos(angle / 2)];
const rotate = (q, v) => {
  const r = mul(mul(q, [...v, 0]), [-q[0], -q[1], -q[2], q[3]]);
  return [r[0], r[1], r[2]];
};
const unit = (q) => { const n = Math.hypot(...q); return n > 0 ? q.map((v) => v / n) : [0, 0, 0, 1]; };
const REST = Array.from({ length: 20 }, () => [0, 0, 0, 1]);
REST[1] = REST[5] = axisAngle([0, 0, 1], Math.PI);
REST[12] = axisAngle([0, 0, 1], Math.PI / 2);
REST[15] = axisAngle([0, 0, 1], -Math.PI / 2);
REST[3] = REST[7] = axisAngle([1, 0, 0], (7 * Math.PI) / 18);
REST[4] = REST[8] = axisAngle([1, 0, 0], Math.PI / 9);

// FK of one frame: loc 3, rot 80, off 12, len 20 -> { positions: [[x,y,z] x 20], world: [q x 20] }
function referenceFk(loc, rot, off, len) {
  const world = [];
  for (let j = 0; j < 20; j++) {
    const q = unit(Array.from(rot.slice(j * 4, j * 4 + 4)));
    world[j] = j === 0 ? q : mul(mul(world[PARENTS[j]], REST[j]), q);
  }
  const P = [];
  const along = (parent) => rotate(world[parent], [0, len[parent], 0]).map((v, k) => v + P[parent][k]);
  P[0] = Array.from(loc);
  for (const j of [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 18, 19, 12, 13, 14, 15, 16, 17]) {
    if (j === 1 || j === 5) P[j] = [0, 1, 2].map((k) => P[0][k] + off[(j === 1 ? 0 : 1) * 3 + k]);
    else if (j === 12 || j === 15) P[j] = [0, 1, 2].map((k) => P[18][k] + off[(j === 12 ? 2 : 3) * 3 + k]);
    else P[j] = along(PARENTS[j]);
  }
  return { positions: P, world };
}

let tmp;
let decoder;
let segment;
const FRAMES = 5;

before(async () => {
  tmp = tempDir();
  decoder = await createDecoder();
  const rng = random(11);
  const rot = Array.from({ length: FRAMES * 80 }, () => rng.next() * 2 - 1);
  const loc = Array.from({ length: FRAMES * 3 }, () => rng.next() * 10 - 5);
  const off = Array.from({ length: FRAMES * 12 }, () => rng.next() * 0.4 - 0.2);
  const len = Array.from({ length: 20 }, () => 0.05 + rng.next() * 0.4);
  const b64 = (values, shape) => Buffer.from(zfpCompress(tmp.dir, values, shape, { reversible: true }).stream).toString('base64');
  const ball = ballSegment(tmp.dir, FRAMES).doc.rigs[0];
  segment = decoder.decode(JSON.stringify({
    version: '0.3.0', header: { startFrame: 50, endFrame: 50 + FRAMES - 1, fps: 30 },
    rigs: [
      { id: 'h', type: 'athelete', name: '', numRot: 20, numOff: 4, numLen: 20, loc: b64(loc, [3, FRAMES]),
        boneRot: b64(rot, [80, FRAMES]), boneOff: b64(off, [12, FRAMES]), boneLen: b64(len, [20]) },
      ball,
    ],
  }));
});
after(() => {
  segment.free();
  decoder.destroy();
  tmp.cleanup();
});

function assertPose(pose, reference, context) {
  for (let j = 0; j < 20; j++) {
    for (let k = 0; k < 3; k++) {
      const got = pose.positions[j * 3 + k];
      const want = reference.positions[j][k];
      assert.ok(Math.abs(got - want) < 2e-5, `${context} joint ${j}[${k}]: ${got} vs ${want}`);
    }
    const q = Array.from(pose.rotations.subarray(j * 4, j * 4 + 4));
    const dot = Math.abs(q.reduce((s, v, i) => s + v * reference.world[j][i], 0));
    assert.ok(dot > 1 - 1e-5, `${context} world rotation ${j} (|dot| ${dot})`);
  }
}

test('pose at whole frames equals the forward kinematics of docs/skeleton.md on the decoded arrays', () => {
  const rig = segment.rigs[0];
  for (let f = 0; f < FRAMES; f++) {
    const ref = referenceFk(rig.loc.subarray(f * 3, f * 3 + 3), rig.boneRot.subarray(f * 80, f * 80 + 80),
      rig.boneOff.subarray(f * 12, f * 12 + 12), rig.boneLen);
    const pose = rig.pose(50 + f);
    assert.equal(pose.frame, 50 + f);
    assertPose(pose, ref, `frame ${50 + f}`);
  }
});

test('pose at fractional frames equals FK of the sampled pose; out is reused; clamping', () => {
  const rig = segment.rigs[0];
  const out = rig.pose(50);
  for (const frame of [50.5, 51.25, 53.9]) {
    const s = sampleRig(rig, frame);
    assert.equal(rig.pose(frame, out), out);
    assertPose(out, referenceFk(s.loc, s.boneRot, s.boneOff, s.boneLen), `frame ${frame}`);
  }
  const last = rig.pose(1e9);
  assert.equal(last.frame, 50 + FRAMES - 1);
  assert.deepEqual(Array.from(last.positions), Array.from(rig.pose(50 + FRAMES - 1).positions));
});

test('pose refuses non-humanoids, NaN frames and freed segments', async () => {
  assert.throws(() => segment.rigs[1].pose(50), (e) => e instanceof RigDecodeError && e.code === 'INVALID_ARGUMENT');
  assert.throws(() => segment.rigs[0].pose(NaN), (e) => e.code === 'INVALID_ARGUMENT');
  assert.throws(() => segment.rigs[0].pose('50'), (e) => e.code === 'INVALID_ARGUMENT');
  const other = await createDecoder();
  const seg = other.decode(ballSegment(tmp.dir, 3).json);
  const rig = seg.rigs[0];
  seg.free();
  assert.throws(() => rig.pose(0), SegmentFreedError);
  other.destroy();
});
