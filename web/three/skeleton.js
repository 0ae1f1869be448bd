// The humanoid skeleton of DESIGN.md "Skeleton and pose": joint order, parents, rest (T-pose)
// rotations and the model's default proportions. Pure data + tiny helpers, no three.js import, so
// tests and tools can use the same tables without a renderer.

/** Joint names in the seed's index order (boneRot index i = joint i). */
export const HUMANOID_JOINTS = Object.freeze([
  'pelvis', 'rHip', 'rKnee', 'rAnkle', 'rToeBase',
  'lHip', 'lKnee', 'lAnkle', 'lToeBase',
  'spine2', 'spine3', 'spine4',
  'rShoulder', 'rElbow', 'rWrist',
  'lShoulder', 'lElbow', 'lWrist',
  'baseNeck', 'baseHead',
]);

/** Parent joint of each joint (-1 for the root). */
export const HUMANOID_PARENTS = Object.freeze(
  [-1, 0, 1, 2, 3, 0, 5, 6, 7, 0, 9, 10, 11, 12, 13, 11, 15, 16, 11, 18]);

export const HUMANOID_JOINT_COUNT = 20;

/** Joints whose position comes from boneOff[k] (or the model default offset) instead of the
 *  parent's bone: hips hang off the pelvis, shoulders off the base of the neck. */
export const OFFSET_JOINTS = Object.freeze({ 1: 0, 5: 1, 12: 2, 15: 3 });

function axisAngle(x, y, z, angle) {
  const s = Math.sin(angle / 2);
  return Object.freeze([x * s, y * s, z * s, Math.cos(angle / 2)]);
}
const IDENTITY = Object.freeze([0, 0, 0, 1]);

/** Rest rotation R_i of each joint relative to its parent, xyzw. */
export const HUMANOID_REST_ROTATIONS = Object.freeze(HUMANOID_PARENTS.map((_, i) => {
  switch (i) {
    case 1: case 5: return axisAngle(0, 0, 1, Math.PI);          // legs point down
    case 12: return axisAngle(0, 0, 1, Math.PI / 2);             // right arm to -X
    case 15: return axisAngle(0, 0, 1, -Math.PI / 2);            // left arm to +X
    case 3: case 7: return axisAngle(1, 0, 0, (7 * Math.PI) / 18); // ankles
    case 4: case 8: return axisAngle(1, 0, 0, Math.PI / 9);      // toes
    default: return IDENTITY;
  }
}));

/** Model default length (metres) of the bone that starts at each joint, used when a rig has no
 *  boneLen. A tip joint's length sizes its end piece (toe, hand, head). */
export const DEFAULT_BONE_LENGTHS = Object.freeze([
  0.10,                    // pelvis -> spine2
  0.42, 0.40, 0.14, 0.06,  // right thigh, shin, foot, toe
  0.42, 0.40, 0.14, 0.06,  // left
  0.12, 0.12, 0.20,        // spine2 -> spine3 -> spine4 -> baseNeck
  0.28, 0.25, 0.08,        // right upper arm, forearm, hand
  0.28, 0.25, 0.08,        // left
  0.10, 0.22,              // neck, head
]);

/** Model default offsets, in the frame of the joint they hang from (pelvis W_0 for the hips,
 *  spine4 W_11 for the shoulders): index = boneOff index (0 rHip, 1 lHip, 2 rShoulder, 3 lShoulder). */
export const DEFAULT_OFFSETS = Object.freeze([
  Object.freeze([-0.09, 0, 0]), Object.freeze([0.09, 0, 0]),
  Object.freeze([-0.17, -0.03, 0]), Object.freeze([0.17, -0.03, 0]),
]);

/** Is this decoded rig played as a humanoid? (DESIGN.md decision 6: 20 rotations, whatever type.) */
export function isHumanoidRig(rig) {
  return rig.numRot === HUMANOID_JOINT_COUNT;
}

/** Is this decoded rig played as a ball? */
export function isBallRig(rig) {
  return !isHumanoidRig(rig) && String(rig.type).toLowerCase() === 'ball';
}

/** Bone lengths for a rig: boneLen[i] for each joint i < numLen whose value is finite and >= 0,
 *  the model default otherwise (a hostile NaN must not poison the whole pose). Returns 20 numbers. */
export function boneLengthsOf(rig) {
  const out = DEFAULT_BONE_LENGTHS.slice();
  const given = rig && rig.boneLen ? Math.min(rig.numLen | 0, rig.boneLen.length, HUMANOID_JOINT_COUNT) : 0;
  for (let i = 0; i < given; i++) {
    const v = rig.boneLen[i];
    if (Number.isFinite(v) && v >= 0) out[i] = v;
  }
  return out;
}
