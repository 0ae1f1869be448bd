// toAnimationClip: a decoded frame range of one rig as a three.js AnimationClip, so it can be
// played with AnimationMixer or retargeted with SkeletonUtils. Track values are fresh arrays
// (never views of decoder memory).
import * as THREE from 'three';
import { FIELD_VALUES, createPose, samplePair } from 'rigstream';
import {
  HUMANOID_JOINTS, HUMANOID_REST_ROTATIONS, HUMANOID_JOINT_COUNT, OFFSET_JOINTS,
  DEFAULT_OFFSETS, boneLengthsOf, isHumanoidRig, offsetJointPosition, worldRotations,
} from './skeleton.js';

/**
 * @param segments one decoded segment or an array of them (any order; the first segment holding
 *   a frame wins)
 * @param rigId the rig to convert
 * @param options {startFrame, endFrame (inclusive, default: everything the rig has),
 *   name (default rigId), fps (default the segment's)}
 * @returns THREE.AnimationClip whose tracks target the bones of a HumanoidModel by joint name
 *   (`pelvis.position`, `<joint>.quaternion`, and the hips'/shoulders' `.position` when the rig
 *   has boneOff). Non-humanoid rigs get `.position`/`.quaternion` tracks on the object itself.
 *   Throws RangeError when the rig has no frame in the range.
 */
export function toAnimationClip(segments, rigId, options = {}) {
  const list = Array.isArray(segments) ? segments : [segments];
  const frames = collectFrames(list, rigId, options.startFrame, options.endFrame);
  if (!frames.length) throw new RangeError(`rig ${JSON.stringify(rigId)} has no frames in the range`);
  const fps = options.fps ?? (list.find((s) => s.fps > 0)?.fps || 30);
  const first = frames[0].frame;
  const times = new Float32Array(frames.map((f) => (f.frame - first) / fps));
  const rig0 = frames[0].rig;
  const tracks = isHumanoidRig(rig0) ? humanoidTracks(frames, times) : objectTracks(frames, times);
  return new THREE.AnimationClip(options.name ?? String(rigId), times[times.length - 1], tracks);
}

function collectFrames(list, rigId, from, to) {
  const byFrame = new Map();
  for (const seg of list) {
    for (const rig of seg.rigs) {
      if (rig.id !== rigId) continue;
      checkRigData(rig);
      for (let f = rig.startFrame; f <= rig.endFrame; f++) {
        if ((from !== undefined && f < from) || (to !== undefined && f > to) || byFrame.has(f)) continue;
        byFrame.set(f, { frame: f, rig, index: f - rig.startFrame });
      }
    }
  }
  return [...byFrame.values()].sort((a, b) => a.frame - b.frame);
}

// A rig whose arrays are shorter than its frames say (detached: a segment released to its
// decoder, or evicted by a SegmentTimeline) would give NaN tracks; say so instead.
function checkRigData(rig) {
  const frames = rig.endFrame - rig.startFrame + 1;
  const decoded = (field) => !rig.fields || rig.fields.includes(field);  // decode option `fields`
  const short = (field) => decoded(field) && rig[field].length < FIELD_VALUES[field](rig);
  if (short('loc') || short('boneRot')) {
    throw new RangeError(`toAnimationClip: rig ${JSON.stringify(rig.id)} [${rig.startFrame}, ${rig.endFrame}] has ` +
      `${rig.loc.length} loc and ${rig.boneRot.length} boneRot values for ${frames} frames: a released or evicted segment? ` +
      'Keep a copy (toArrays()) of segments you convert later');
  }
}

const q = new THREE.Quaternion();
const rest = new THREE.Quaternion();

function humanoidTracks(frames, times) {
  const n = frames.length;
  const model = new PoseFrames(frames[0].rig);
  const rot = Array.from({ length: HUMANOID_JOINT_COUNT }, () => new Float32Array(n * 4));
  const root = new Float32Array(n * 3);
  const offsetJoints = Object.keys(OFFSET_JOINTS).map(Number);
  const offsetPos = offsetJoints.map(() => new Float32Array(n * 3));
  frames.forEach(({ rig, index }, k) => {
    const pose = model.at(rig, index);
    root.set(pose.loc, k * 3);
    for (let j = 0; j < HUMANOID_JOINT_COUNT; j++) model.local[j].toArray(rot[j], k * 4);
    if (model.withOffsets) offsetJoints.forEach((j, o) => model.offsetJoint(j).toArray(offsetPos[o], k * 3));
  });
  const tracks = [new THREE.VectorKeyframeTrack('pelvis.position', times, root)];
  for (let j = 0; j < HUMANOID_JOINT_COUNT; j++) tracks.push(new THREE.QuaternionKeyframeTrack(`${HUMANOID_JOINTS[j]}.quaternion`, times, rot[j]));
  if (model.withOffsets) offsetJoints.forEach((j, o) => tracks.push(new THREE.VectorKeyframeTrack(`${HUMANOID_JOINTS[j]}.position`, times, offsetPos[o])));
  return tracks;
}

// One humanoid frame as HumanoidModel's bones hold it: local rotations R_i * q_i from the one
// sampling kernel (samplePair), offset joints placed by skeleton.js's offsetJointPosition.
class PoseFrames {
  constructor(rig) {
    this.pose = createPose(rig);
    this.lengths = boneLengthsOf(rig);
    this.withOffsets = rig.numOff >= DEFAULT_OFFSETS.length;
    this.local = Array.from({ length: HUMANOID_JOINT_COUNT }, () => new THREE.Quaternion());
    this.world = Array.from({ length: HUMANOID_JOINT_COUNT }, () => new THREE.Quaternion());
    this.position = [0, 0, 0];
    this.vector = new THREE.Vector3();
  }

  at(rig, index) {
    samplePair(rig, index, rig, index, 0, this.pose);
    for (let j = 0; j < HUMANOID_JOINT_COUNT; j++) {
      this.local[j].fromArray(HUMANOID_REST_ROTATIONS[j]).multiply(q.fromArray(this.pose.boneRot, j * 4));
    }
    worldRotations(this.local, this.world);
    return this.pose;
  }

  offsetJoint(joint) {
    const k = OFFSET_JOINTS[joint];
    const offset = Array.from(this.pose.boneOff.subarray(k * 3, k * 3 + 3));
    const applyFrameInverse = (v, frameJoint) => {
      this.vector.fromArray(v).applyQuaternion(rest.copy(this.world[frameJoint]).invert()).toArray(v);
    };
    return this.vector.fromArray(offsetJointPosition(joint, offset, applyFrameInverse, this.lengths, this.position));
  }
}

function objectTracks(frames, times) {
  const n = frames.length;
  const pos = new Float32Array(n * 3);
  const rot = new Float32Array(n * 4);
  const pose = createPose(frames[0].rig);
  frames.forEach(({ rig, index }, k) => {
    samplePair(rig, index, rig, index, 0, pose);
    pos.set(pose.loc, k * 3);
    if (rig.numRot > 0) rot.set(pose.boneRot.subarray(0, 4), k * 4);
    else rot.set([0, 0, 0, 1], k * 4);
  });
  return [new THREE.VectorKeyframeTrack('.position', times, pos), new THREE.QuaternionKeyframeTrack('.quaternion', times, rot)];
}
