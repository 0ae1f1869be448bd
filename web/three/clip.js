// toAnimationClip: a decoded frame range of one rig as a three.js AnimationClip, so it can be
// played with AnimationMixer or retargeted with SkeletonUtils. Track values are fresh arrays
// (never views of decoder memory).
import * as THREE from 'three';
import {
  HUMANOID_JOINTS, HUMANOID_REST_ROTATIONS, HUMANOID_JOINT_COUNT, OFFSET_JOINTS,
  DEFAULT_OFFSETS, boneLengthsOf, isHumanoidRig,
} from './skeleton.js';
import { normalizeQuat } from './sampling.js';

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
      for (let f = rig.startFrame; f <= rig.endFrame; f++) {
        if ((from !== undefined && f < from) || (to !== undefined && f > to) || byFrame.has(f)) continue;
        byFrame.set(f, { frame: f, rig, index: f - rig.startFrame });
      }
    }
  }
  return [...byFrame.values()].sort((a, b) => a.frame - b.frame);
}

const q = new THREE.Quaternion();
const rest = new THREE.Quaternion();
const v = new THREE.Vector3();

function humanoidTracks(frames, times) {
  const n = frames.length;
  const lengths = boneLengthsOf(frames[0].rig);
  const rot = Array.from({ length: HUMANOID_JOINT_COUNT }, () => new Float32Array(n * 4));
  const root = new Float32Array(n * 3);
  const withOffsets = frames[0].rig.numOff > 0;
  const offsetPos = {};
  for (const j of Object.keys(OFFSET_JOINTS)) offsetPos[j] = new Float32Array(n * 3);
  const local = Array.from({ length: HUMANOID_JOINT_COUNT }, () => new THREE.Quaternion());
  const qn = new Float64Array(4);
  frames.forEach(({ rig, index }, k) => {
    for (let c = 0; c < 3; c++) root[k * 3 + c] = rig.loc[index * 3 + c];
    for (let j = 0; j < HUMANOID_JOINT_COUNT; j++) {
      normalizeQuat(rig.boneRot, (index * 20 + j) * 4, qn, 0);
      local[j].fromArray(HUMANOID_REST_ROTATIONS[j]).multiply(q.set(qn[0], qn[1], qn[2], qn[3]));
      local[j].toArray(rot[j], k * 4);
    }
    if (!withOffsets) return;
    const w0 = local[0];
    const w11 = w0.clone().multiply(local[9]).multiply(local[10]).multiply(local[11]);
    for (const [j, off] of Object.entries(OFFSET_JOINTS)) {
      const atNeck = j === '12' || j === '15';
      if (off < rig.numOff) {
        v.set(rig.boneOff[(index * rig.numOff + off) * 3], rig.boneOff[(index * rig.numOff + off) * 3 + 1], rig.boneOff[(index * rig.numOff + off) * 3 + 2]);
        v.applyQuaternion(rest.copy(atNeck ? w11 : w0).invert());
      } else {
        v.fromArray(DEFAULT_OFFSETS[off]);
      }
      if (atNeck) v.y += lengths[11];
      v.toArray(offsetPos[j], k * 3);
    }
  });
  const tracks = [new THREE.VectorKeyframeTrack('pelvis.position', times, root)];
  for (let j = 0; j < HUMANOID_JOINT_COUNT; j++) tracks.push(new THREE.QuaternionKeyframeTrack(`${HUMANOID_JOINTS[j]}.quaternion`, times, rot[j]));
  if (withOffsets) for (const j of Object.keys(OFFSET_JOINTS)) tracks.push(new THREE.VectorKeyframeTrack(`${HUMANOID_JOINTS[j]}.position`, times, offsetPos[j]));
  return tracks;
}

function objectTracks(frames, times) {
  const n = frames.length;
  const pos = new Float32Array(n * 3);
  const rot = new Float32Array(n * 4);
  const qn = new Float64Array(4);
  frames.forEach(({ rig, index }, k) => {
    for (let c = 0; c < 3; c++) pos[k * 3 + c] = rig.loc[index * 3 + c];
    if (rig.numRot > 0) normalizeQuat(rig.boneRot, index * rig.numRot * 4, qn, 0);
    else qn.set([0, 0, 0, 1]);
    rot.set(qn, k * 4);
  });
  return [new THREE.VectorKeyframeTrack('.position', times, pos), new THREE.QuaternionKeyframeTrack('.quaternion', times, rot)];
}
