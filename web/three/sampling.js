// Sampling decoded rig arrays at a fractional frame: root position lerp, quaternion slerp with the
// double-cover fix (q and -q are the same rotation: interpolate along the shorter arc), and
// normalisation of every decoded quaternion (lossy zfp output is never exactly unit length).
// Pure functions on typed arrays; no three.js, no allocation per call.

// Quaternion normalisation and slerp come from the decoder package, so the player and
// rigstream's own sampleRig interpolate identically.
import { normalizeQuat, slerpQuat } from 'rigstream';

export { normalizeQuat, slerpQuat };

function finiteOr(v, fallback) {
  return Number.isFinite(v) ? v : fallback;
}

/**
 * Samples one rig between frame `ia` of rig data `a` and frame `ib` of rig data `b` (b may be a
 * different segment's copy of the same rig: gapless joins) at weight t in [0,1].
 * `a`/`b` are decoded rigs (loc, boneRot, boneOff Float32Arrays, numRot, numOff); pass b = a,
 * ib = ia for no interpolation. Writes out.loc (3), out.rot (numRot*4), out.off (numOff*3),
 * sized from `a`; counts that differ between a and b (a hostile stream) fall back to a alone.
 */
export function sampleRig(a, ia, b, ib, t, out) {
  const sameShape = b.numRot === a.numRot && b.numOff === a.numOff;
  if (!sameShape) { b = a; ib = ia; }
  const la = ia * 3, lb = ib * 3;
  for (let k = 0; k < 3; k++) {
    const va = finiteOr(a.loc[la + k], 0);
    out.loc[k] = va + (finiteOr(b.loc[lb + k], va) - va) * t;
  }
  const nr = a.numRot;
  for (let j = 0; j < nr; j++) {
    slerpQuat(a.boneRot, (ia * nr + j) * 4, b.boneRot, (ib * nr + j) * 4, t, out.rot, j * 4);
  }
  const no = a.numOff;
  for (let j = 0; j < no * 3; j++) {
    const va = finiteOr(a.boneOff[ia * no * 3 + j], 0);
    out.off[j] = va + (finiteOr(b.boneOff[ib * no * 3 + j], va) - va) * t;
  }
}

/** Allocates an output buffer for sampleRig sized for `rig`. */
export function createPoseBuffer(rig) {
  return {
    loc: new Float64Array(3),
    rot: new Float64Array(Math.max(0, rig.numRot) * 4),
    off: new Float64Array(Math.max(0, rig.numOff) * 3),
  };
}
