// Sampling a decoded rig at a fractional frame: linear interpolation of locations and offsets,
// slerp of rotations with the double-cover sign fix, every quaternion normalised (DESIGN.md:
// each decoded q is normalised before use). Pure JavaScript: works on live segments' views and on
// copies (rig.copy(), segment.toArrays(), worker results) alike.

// Above this |dot| the quaternions are so close that slerp's sin(theta) loses precision; a
// normalised linear blend is then accurate to float32.
const NLERP_DOT = 0.9995;

function normalizeInto(x, y, z, w, out, at) {
  const length = Math.hypot(x, y, z, w);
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

function makePose(rig) {
  return {
    frame: 0,
    loc: new Float32Array(3),
    boneRot: new Float32Array(rig.numRot * 4),
    boneOff: new Float32Array(rig.numOff * 3),
    boneLen: new Float32Array(rig.numLen),
  };
}

function lerpGroup(source, i0, i1, t, width, out) {
  const a = i0 * width;
  const b = i1 * width;
  for (let k = 0; k < width; k++) out[k] = source[a + k] + (source[b + k] - source[a + k]) * t;
}

/**
 * The pose of `rig` at `frame` (an absolute frame number, fractional allowed; clamped to the rig's
 * [startFrame, endFrame]). `rig` is anything shaped like a decoded rig (startFrame, endFrame,
 * numRot, numOff, numLen, loc, boneRot, boneOff, boneLen). Returns (or fills `out`, a previous
 * result for the same rig, to avoid allocation) { frame, loc, boneRot, boneOff, boneLen }: own
 * Float32Arrays, never views of WASM memory. Rotations are normalised; a rig without rotations or
 * offsets gives empty arrays. Throws RangeError for a non-finite frame or arrays whose lengths do
 * not match the rig's counts.
 */
export function sampleRig(rig, frame, out) {
  if (typeof frame !== 'number' || !Number.isFinite(frame)) {
    throw new RangeError(`rigstream: sample frame must be a finite number, got ${frame}`);
  }
  const frames = rig.endFrame - rig.startFrame + 1;
  checkLength('loc', rig.loc, frames * 3);
  if (rig.numRot > 0) checkLength('boneRot', rig.boneRot, frames * rig.numRot * 4);
  if (rig.numOff > 0) checkLength('boneOff', rig.boneOff, frames * rig.numOff * 3);
  if (rig.numLen > 0) checkLength('boneLen', rig.boneLen, rig.numLen);
  const pose = out || makePose(rig);
  checkLength('out.boneRot', pose.boneRot, rig.numRot * 4);
  checkLength('out.boneOff', pose.boneOff, rig.numOff * 3);
  checkLength('out.boneLen', pose.boneLen, rig.numLen);

  const local = Math.min(Math.max(frame - rig.startFrame, 0), frames - 1);
  const i0 = Math.floor(local);
  const i1 = Math.min(i0 + 1, frames - 1);
  const t = local - i0;
  pose.frame = rig.startFrame + local;
  lerpGroup(rig.loc, i0, i1, t, 3, pose.loc);
  for (let j = 0; j < rig.numRot; j++) {
    slerpQuat(rig.boneRot, (i0 * rig.numRot + j) * 4, rig.boneRot, (i1 * rig.numRot + j) * 4, t,
              pose.boneRot, j * 4);
  }
  if (rig.numOff > 0) lerpGroup(rig.boneOff, i0, i1, t, rig.numOff * 3, pose.boneOff);
  if (rig.numLen > 0) pose.boneLen.set(rig.boneLen.subarray(0, rig.numLen));
  return pose;
}
