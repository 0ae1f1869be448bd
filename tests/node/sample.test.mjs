// The sampling helper against an independent reference: slerp written as a * (a^-1 b)^t (the
// quaternion power form), with the shorter-arc sign fix, on losslessly compressed rotations.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { createDecoder, sampleRig, slerpQuat } from 'rigstream';
import { tempDir, zfpCompress, random } from './helpers.mjs';

let tmp;
let decoder;
let segment;
const FRAMES = 6;
const NUM_ROT = 3;
let rawRot;
let rawLoc;

before(async () => {
  tmp = tempDir();
  decoder = await createDecoder();
  const rng = random(5);
  rawRot = [];
  for (let f = 0; f < FRAMES; f++) {
    for (let j = 0; j < NUM_ROT; j++) {
      const q = [rng.next() - 0.5, rng.next() - 0.5, rng.next() - 0.5, rng.next() - 0.5];
      const scale = (0.5 + rng.next() * 1.5) * (f % 2 === 1 && j === 0 ? -1 : 1);  // unnormalised, sign flips
      rawRot.push(...q.map((v) => Math.fround(v * scale)));
    }
  }
  rawLoc = Array.from({ length: FRAMES * 3 }, (_, i) => Math.fround(i * 0.75 - 2));
  const b64 = (values, shape) => Buffer.from(zfpCompress(tmp.dir, values, shape, { reversible: true }).stream).toString('base64');
  segment = decoder.decode(JSON.stringify({
    version: '0.3.0', header: { startFrame: 100, endFrame: 100 + FRAMES - 1, fps: 30 },
    rigs: [{ id: 'r', type: 'stick', name: '', numRot: NUM_ROT, numLen: 2,
      loc: b64(rawLoc, [3, FRAMES]), boneRot: b64(rawRot, [NUM_ROT * 4, FRAMES]),
      boneLen: b64([0.25, 0.5], [2]) }],
  }));
});
after(() => {
  segment.free();
  decoder.destroy();
  tmp.cleanup();
});

const mul = (a, b) => [
  a[3] * b[0] + a[0] * b[3] + a[1] * b[2] - a[2] * b[1],
  a[3] * b[1] - a[0] * b[2] + a[1] * b[3] + a[2] * b[0],
  a[3] * b[2] + a[0] * b[1] - a[1] * b[0] + a[2] * b[3],
  a[3] * b[3] - a[0] * b[0] - a[1] * b[1] - a[2] * b[2],
];
const unit = (q) => { const n = Math.hypot(...q); return q.map((v) => v / n); };
const conj = (q) => [-q[0], -q[1], -q[2], q[3]];
function referenceSlerp(a, b, t) {
  a = unit(a); b = unit(b);
  if (a.reduce((s, v, i) => s + v * b[i], 0) < 0) b = b.map((v) => -v);
  const r = mul(conj(a), b);
  const angle = Math.acos(Math.min(1, r[3]));
  const axis = Math.hypot(r[0], r[1], r[2]);
  const power = axis < 1e-12 ? [0, 0, 0, 1]
    : [...[0, 1, 2].map((k) => (r[k] / axis) * Math.sin(t * angle)), Math.cos(t * angle)];
  return mul(a, power);
}
const quat = (list, frame, joint) => list.slice((frame * NUM_ROT + joint) * 4, (frame * NUM_ROT + joint) * 4 + 4);

test('decoded rotations are the lossless input (the fixture is exact)', () => {
  assert.deepEqual(Array.from(segment.rigs[0].boneRot), rawRot);
});

test('fractional frames: slerp on the shorter arc, normalised, equal to the reference', () => {
  const rig = segment.rigs[0];
  for (const frame of [100, 100.25, 101.5, 102.999, 103, 104.75]) {
    const pose = rig.sample(frame);
    const i0 = Math.floor(frame - 100);
    const t = frame - 100 - i0;
    assert.equal(pose.frame, frame);
    for (let j = 0; j < NUM_ROT; j++) {
      const want = referenceSlerp(quat(rawRot, i0, j), quat(rawRot, Math.min(i0 + 1, FRAMES - 1), j), t);
      const got = Array.from(pose.boneRot.subarray(j * 4, j * 4 + 4));
      assert.ok(Math.abs(Math.hypot(...got) - 1) < 1e-6, `|q| = 1 at frame ${frame}`);
      got.forEach((v, k) => assert.ok(Math.abs(v - want[k]) < 2e-6, `frame ${frame} joint ${j}[${k}]: ${v} vs ${want[k]}`));
    }
    for (let k = 0; k < 3; k++) {
      const want = rawLoc[i0 * 3 + k] + (rawLoc[Math.min(i0 + 1, FRAMES - 1) * 3 + k] - rawLoc[i0 * 3 + k]) * t;
      assert.ok(Math.abs(pose.loc[k] - want) < 1e-5, `loc[${k}] at ${frame}`);
    }
    assert.deepEqual(Array.from(pose.boneLen), [0.25, 0.5]);
  }
});

test('the sign fix: a flipped quaternion (same rotation) interpolates without a detour', () => {
  const a = [0.1, 0.2, 0.3, 0.9];
  const b = a.map((v) => -v * 2);
  const out = new Float32Array(4);
  slerpQuat(a, 0, b, 0, 0.5, out, 0);
  const ua = unit(a);
  const dot = ua.reduce((s, v, i) => s + v * out[i], 0);
  assert.ok(dot > 0.999999, `midpoint of q and -2q is q itself (dot ${dot})`);
});

test('clamping, reuse of `out`, copies and bad frames', () => {
  const rig = segment.rigs[0];
  const first = rig.sample(100);
  assert.deepEqual(Array.from(rig.sample(-1e9).boneRot), Array.from(first.boneRot));
  assert.equal(rig.sample(1e9).frame, 100 + FRAMES - 1);
  const out = rig.sample(101);
  assert.equal(rig.sample(102.5, out), out);
  assert.deepEqual(Array.from(sampleRig(rig.copy(), 102.5).boneRot), Array.from(out.boneRot));
  assert.deepEqual(Array.from(sampleRig(segment.toArrays().rigs[0], 102.5).loc), Array.from(out.loc));
  assert.throws(() => rig.sample(NaN), RangeError);
  assert.throws(() => rig.sample(Infinity), RangeError);
  assert.throws(() => sampleRig({ ...rig.copy(), boneRot: new Float32Array(3) }, 100), RangeError);
  const zero = new Float32Array(4);
  slerpQuat([0, 0, 0, 0], 0, [0, 0, 0, 0], 0, 0.3, zero, 0);
  assert.deepEqual(Array.from(zero), [0, 0, 0, 1], 'a zero quaternion samples as the identity');
});
