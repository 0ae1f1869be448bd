// Sampling decoded rig arrays at a fractional frame: root position lerp, quaternion slerp with the
// double-cover fix (q and -q are the same rotation: interpolate along the shorter arc), and
// normalisation of every decoded quaternion (lossy zfp output is never exactly unit length).
// Pure functions on typed arrays; no three.js, no allocation per call.

/** Normalises quaternion `src[o..o+3]` into `dst[d..d+3]`; a zero, NaN or infinite quaternion
 *  becomes the identity so hostile data cannot produce NaN bone matrices. */
export function normalizeQuat(src, o, dst, d) {
  const x = src[o], y = src[o + 1], z = src[o + 2], w = src[o + 3];
  const n = Math.sqrt(x * x + y * y + z * z + w * w);
  if (!(n > 1e-12) || !Number.isFinite(n)) {
    dst[d] = 0; dst[d + 1] = 0; dst[d + 2] = 0; dst[d + 3] = 1;
    return;
  }
  dst[d] = x / n; dst[d + 1] = y / n; dst[d + 2] = z / n; dst[d + 3] = w / n;
}

const qa = new Float64Array(4);
const qb = new Float64Array(4);

/** Writes slerp(normalize(a), normalize(b), t) into dst[d..d+3] taking the shorter arc. */
export function slerpQuat(a, ao, b, bo, t, dst, d) {
  normalizeQuat(a, ao, qa, 0);
  normalizeQuat(b, bo, qb, 0);
  let dot = qa[0] * qb[0] + qa[1] * qb[1] + qa[2] * qb[2] + qa[3] * qb[3];
  let sign = 1;
  if (dot < 0) { dot = -dot; sign = -1; }
  let wa, wb;
  if (dot > 0.9995) {                      // nearly parallel: lerp then renormalise
    wa = 1 - t; wb = t * sign;
  } else {
    const theta = Math.acos(Math.min(1, dot));
    const s = Math.sin(theta);
    wa = Math.sin((1 - t) * theta) / s;
    wb = (Math.sin(t * theta) / s) * sign;
  }
  for (let k = 0; k < 4; k++) qa[k] = wa * qa[k] + wb * qb[k];
  normalizeQuat(qa, 0, dst, d);
}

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
