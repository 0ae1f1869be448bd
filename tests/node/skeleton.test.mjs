// One skeleton: the three.js player's HumanoidModel, fed by the package's sampling kernel, puts
// every joint where the C++ pose maths (rig.pose(), compiled into the module) puts it, for rigs
// with and without their own bone lengths and offsets, at whole and fractional frames. Both
// sides take the default proportions from the C++ core (the generated constants), so a retyped
// or drifted table fails here.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { createDecoder, sampleRig, createPose, DEFAULT_BONE_LENGTHS, HUMANOID_JOINT_COUNT } from 'rigstream';
import { HumanoidModel, boneLengthsOf } from 'rigstream/three';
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
