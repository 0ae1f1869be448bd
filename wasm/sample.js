// The one sampling kernel of the JavaScript side (rig.sample, sampleRig, the three.js player and
// its clip export all use it): linear interpolation of locations and offsets, slerp of rotations
// on the shorter arc (q and -q are the same rotation), every quaternion normalised first (decoded
// zfp values are never exactly unit length; docs/skeleton.md). It mirrors pose::sample of the C++
// core. Pure JavaScript: works on live segments' views and on copies (rig.copy(),
// segment.toArrays(), worker results) alike, with no allocation per call.
import { FIELD_VALUES } from './field-values.js';

// Above this |dot| the quaternions are so close that slerp's sin(theta) loses precision; a
// normalised linear blend is then accurate to float32.
const NLERP_DOT = 0.9995;

function normalizeInto(x, y, z, w, out, at) {
  // sqrt of the sum, not Math.hypot: hypot's overflow guard makes it several times slower.
  const length = Math.sqrt(x * x + y * y + z * z + w * w);
  if (!(length > 0) || !Number.isFinite(length)) {
    // A zero (or non-finite) quaternion has no direction: use the identity (rest pose).
    out[at] = 0; out[at + 1] = 0; out[at + 2] = 0; out[at + 3] = 1;
    return;
  }
  out[at] = x / length; out[at + 1] = y / length; out[at + 2] = z / length; out[at + 3] = w / length;
}

const scratchA = new Float64Array(4);
const scratchB = new Float64Array(4);

/**
 * Spherical linear interpolation between quaternions a[ai..ai+3] and b[bi..bi+3] (x, y, z, w) at
 * t in [0, 1], written normalised to out[oi..oi+3]. Inputs need not be normalised. When a and b
 * are more than 90 degrees apart on the 4-sphere, b is negated first (q and -q are the same
 * rotation), so the result follows the shorter arc.
 */
export function slerpQuat(a, ai, b, bi, t, out, oi) {
  normalizeInto(a[ai], a[ai + 1], a[ai + 2], a[ai + 3], scratchA, 0);
  normalizeInto(b[bi], b[bi + 1], b[bi + 2], b[bi + 3], scratchB, 0);
  let dot = scratchA[0] * scratchB[0] + scratchA[1] * scratchB[1] + scratchA[2] * scratchB[2] + scratchA[3] * scratchB[3];
  let sign = 1;
  if (dot < 0) { sign = -1; dot = -dot; }
  let wa, wb;
  if (dot > NLERP_DOT) {
    wa = 1 - t;
    wb = t * sign;
  } else {
    const theta = Math.acos(dot);
    const s = Math.sin(theta);
    wa = Math.sin((1 - t) * theta) / s;
    wb = (Math.sin(t * theta) / s) * sign;
  }
  normalizeInto(
    wa * scratchA[0] + wb * scratchB[0], wa * scratchA[1] + wb * scratchB[1],
    wa * scratchA[2] + wb * scratchB[2], wa * scratchA[3] + wb * scratchB[3], out, oi);
}

/** Normalises the quaternion q[qi..qi+3] into out[oi..oi+3] (a zero quaternion gives the identity). */
export function normalizeQuat(q, qi, out, oi) {
  normalizeInto(q[qi], q[qi + 1], q[qi + 2], q[qi + 3], out, oi);
}

function checkLength(name, array, expected) {
  if (!array || array.length !== expected) {
    throw new RangeError(`rigstream: ${name} holds ${array ? array.length : 0} values, expected ${expected}`);
  }
}

/** A pose buffer for `rig` (anything with numRot, numOff, numLen): what sampleRig and
 *  samplePair fill. Reuse it from frame to frame to sample without allocating. */
export function createPose(rig) {
  return {
    frame: 0,
    loc: new Float32Array(3),
    boneRot: new Float32Array(Math.max(0, rig.numRot | 0) * 4),
    boneOff: new Float32Array(Math.max(0, rig.numOff | 0) * 3),
    boneLen: new Float32Array(Math.max(0, rig.numLen | 0)),
  };
}

// A decoded value that is not finite (hostile input) must not poison a pose: the other end of
// the interpolation stands in for it, and 0 when neither is finite.
function lerpFinite(va, vb, t) {
  if (!Number.isFinite(va)) va = Number.isFinite(vb) ? vb : 0;
  if (!Number.isFinite(vb)) vb = va;
  return va + (vb - va) * t;
}

function lerpGroup(a, ai, b, bi, width, t, out) {
  for (let k = 0; k < width; k++) out[k] = lerpFinite(a[ai + k], b[bi + k], t);
}

/**
 * The kernel: the pose between frame index `ia` of rig `a` and frame index `ib` of rig `b` at
 * weight t in [0, 1] (t = 0 is a's frame), written into `out` (createPose(a)). `b` may be
 * another segment's copy of the same rig (gapless joins across segments); pass b = a, ib = ia
 * for a single frame. When b's counts differ from a's (a hostile stream), a alone is used.
 * Indices are not range-checked here (sampleRig does); out.frame is left to the caller.
 */
export function samplePair(a, ia, b, ib, t, out) {
  if (b.numRot !== a.numRot || b.numOff !== a.numOff) { b = a; ib = ia; }
  lerpGroup(a.loc, ia * 3, b.loc, ib * 3, 3, t, out.loc);
  const numRot = a.numRot;
  for (let j = 0; j < numRot; j++) {
    slerpQuat(a.boneRot, (ia * numRot + j) * 4, b.boneRot, (ib * numRot + j) * 4, t, out.boneRot, j * 4);
  }
  const offWidth = a.numOff * 3;
  if (offWidth > 0) lerpGroup(a.boneOff, ia * offWidth, b.boneOff, ib * offWidth, offWidth, t, out.boneOff);
  for (let k = 0; k < a.numLen; k++) out.boneLen[k] = a.boneLen[k];  // no subarray: called per rig per frame
  return out;
}

/**
 * The pose of `rig` at `frame` (an absolute frame number, fractional allowed; clamped to the rig's
 * [startFrame, endFrame]). `rig` is anything shaped like a decoded rig (startFrame, endFrame,
 * numRot, numOff, numLen, loc, boneRot, boneOff, boneLen). Returns (or fills `out`, from
 * createPose or a previous result for the same rig) { frame, loc, boneRot, boneOff, boneLen }:
 * own Float32Arrays, never views of WASM memory. Rotations are normalised; a rig without
 * rotations or offsets gives empty arrays. Throws RangeError for a non-finite frame or arrays
 * whose lengths do not match the rig's counts.
 */
export function sampleRig(rig, frame, out) {
  if (typeof frame !== 'number' || !Number.isFinite(frame)) {
    throw new RangeError(`rigstream: sample frame must be a finite number, got ${frame}`);
  }
  const frames = rig.endFrame - rig.startFrame + 1;
  checkLength('loc', rig.loc, FIELD_VALUES.loc(rig));
  if (rig.numRot > 0) checkLength('boneRot', rig.boneRot, FIELD_VALUES.boneRot(rig));
  if (rig.numOff > 0) checkLength('boneOff', rig.boneOff, FIELD_VALUES.boneOff(rig));
  if (rig.numLen > 0) checkLength('boneLen', rig.boneLen, FIELD_VALUES.boneLen(rig));
  const pose = out || createPose(rig);
  checkLength('out.boneRot', pose.boneRot, rig.numRot * 4);
  checkLength('out.boneOff', pose.boneOff, rig.numOff * 3);
  checkLength('out.boneLen', pose.boneLen, rig.numLen);

  const local = Math.min(Math.max(frame - rig.startFrame, 0), frames - 1);
  const i0 = Math.floor(local);
  const i1 = Math.min(i0 + 1, frames - 1);
  samplePair(rig, i0, rig, i1, local - i0, pose);
  pose.frame = rig.startFrame + local;
  return pose;
}
