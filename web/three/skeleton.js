// The humanoid skeleton of docs/skeleton.md for the player: the tables come from the C++ core
// (include/rigstream/pose.h, generated into the package's constants.js), never retyped here, so
// the player and rig.pose() place every joint alike. Pure data + tiny helpers, no three.js import.
import {
  HUMANOID_JOINTS, HUMANOID_PARENTS, HUMANOID_JOINT_COUNT, HUMANOID_REST_ROTATIONS,
  DEFAULT_BONE_LENGTHS, DEFAULT_OFFSETS, OFFSET_JOINTS, OFFSET_FRAME_JOINTS, OFFSET_BASE_JOINTS,
} from 'rigstream';

export {
  HUMANOID_JOINTS, HUMANOID_PARENTS, HUMANOID_JOINT_COUNT, HUMANOID_REST_ROTATIONS,
  DEFAULT_BONE_LENGTHS, DEFAULT_OFFSETS, OFFSET_JOINTS,
};

/** The head's joint (its bone carries the head's skin piece, and labels go above it). */
export const HEAD_JOINT = HUMANOID_JOINTS.indexOf('baseHead');

/** Where offset joint `joint` (a key of OFFSET_JOINTS) sits in its parent bone's frame
 *  (docs/skeleton.md, "Positions"): `offset` is its world-space boneOff vector, or null for the
 *  model default (already in that frame); applyFrameInverse(v, frameJoint) turns [x, y, z] from
 *  world space into the frame of joint frameJoint (OFFSET_FRAME_JOINTS: the pelvis for hips,
 *  spine4 for shoulders) in place; `lengths` are the rig's bone lengths. Writes out = [x, y, z]. */
export function offsetJointPosition(joint, offset, applyFrameInverse, lengths, out) {
  const k = OFFSET_JOINTS[joint];
  const frameJoint = OFFSET_FRAME_JOINTS[k];
  if (offset) {
    out[0] = offset[0]; out[1] = offset[1]; out[2] = offset[2];
    applyFrameInverse(out, frameJoint);
  } else {
    out[0] = DEFAULT_OFFSETS[k][0]; out[1] = DEFAULT_OFFSETS[k][1]; out[2] = DEFAULT_OFFSETS[k][2];
  }
  // The offset starts at its base joint: the frame joint itself, or (shoulders: baseNeck) the
  // end of the frame joint's bone, len along its +Y.
  if (OFFSET_BASE_JOINTS[k] !== frameJoint) out[1] += lengths[frameJoint];
  return out;
}

/** World rotations W_j = W_parent * local_j (docs/skeleton.md) into out[j], for 20 local
 *  quaternions (three.js Quaternions, or anything with copy and multiply). Returns out. */
export function worldRotations(locals, out) {
  for (let j = 0; j < HUMANOID_JOINT_COUNT; j++) {
    const parent = HUMANOID_PARENTS[j];
    if (parent < 0) out[j].copy(locals[j]);
    else out[j].copy(out[parent]).multiply(locals[j]);
  }
  return out;
}

/** Is this decoded rig played as a humanoid? (docs/format.md: 20 rotations, whatever the type string.) */
export function isHumanoidRig(rig) {
  return rig.numRot === HUMANOID_JOINT_COUNT;
}

/** Is this decoded rig played as a ball? */
export function isBallRig(rig) {
  return !isHumanoidRig(rig) && String(rig.type).toLowerCase() === 'ball';
}

/** Bone lengths for a rig, by the core's rule (docs/skeleton.md): its first 20 boneLen values
 *  when it has at least 20, else the model defaults. A value that is not finite and >= 0 falls
 *  back to its default (a hostile NaN must not poison the whole pose). Returns 20 numbers. */
export function boneLengthsOf(rig) {
  const out = DEFAULT_BONE_LENGTHS.slice();
  if (!rig || !rig.boneLen || !(rig.numLen >= HUMANOID_JOINT_COUNT) || rig.boneLen.length < HUMANOID_JOINT_COUNT) return out;
  for (let i = 0; i < HUMANOID_JOINT_COUNT; i++) {
    const v = rig.boneLen[i];
    if (Number.isFinite(v) && v >= 0) out[i] = v;
  }
  return out;
}
