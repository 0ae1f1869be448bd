// Decoding shared by the worker and the main-thread fallback: the real WASM decoder of the
// `rigstream` package, with every array copied out of WASM memory (then seg.free()), so decoded
// segments are plain objects that outlive the decoder's memory and can be transferred.
import { createDecoder } from 'rigstream';

// One decoder per distinct set of limits on this thread (loaders usually share the defaults).
const decoders = new Map();

/** The decoder of this thread for `limits` (rigstream DecoderLimits; created on first use). An
 *  invalid limit rejects with the package's RigDecodeError (code INVALID_ARGUMENT). */
export function sharedDecoder(limits = {}) {
  const key = JSON.stringify(Object.entries(limits).sort(([a], [b]) => (a < b ? -1 : a > b ? 1 : 0)));
  if (!decoders.has(key)) decoders.set(key, createDecoder({ limits }));
  return decoders.get(key);
}

const FIELDS = ['loc', 'boneRot', 'boneOff', 'boneLen'];

/** Decodes rig JSON bytes into a plain segment {version,startFrame,endFrame,fps,rigs:[...]} whose
 *  Float32Arrays are owned copies, under the decoder `limits`. Throws the decoder's
 *  RigDecodeError (code, path) on bad input. */
export async function decodeToPlain(bytes, limits = {}) {
  const decoder = await sharedDecoder(limits);
  const seg = decoder.decode(bytes);
  try {
    return {
      version: seg.version,
      startFrame: seg.startFrame,
      endFrame: seg.endFrame,
      fps: seg.fps,
      rigs: Array.from(seg.rigs, (rig) => {
        const plain = {
          id: rig.id, type: rig.type, name: rig.name,
          startFrame: rig.startFrame, endFrame: rig.endFrame, frameCount: rig.frameCount,
          numRot: rig.numRot, numOff: rig.numOff, numLen: rig.numLen,
        };
        for (const f of FIELDS) plain[f] = rig[f] ? new Float32Array(rig[f]) : new Float32Array(0);
        return plain;
      }),
    };
  } finally {
    seg.free();
  }
}

/** The transferable buffers of a plain segment (for postMessage). */
export function transferList(plain) {
  const list = [];
  for (const rig of plain.rigs) for (const f of FIELDS) list.push(rig[f].buffer);
  return list;
}

/** A structured-clone-safe description of a decode error. */
export function describeError(err) {
  return {
    name: err && err.name ? String(err.name) : 'Error',
    message: err && err.message ? String(err.message) : String(err),
    code: err && err.code !== undefined ? String(err.code) : 'UNKNOWN',
    path: err && err.path !== undefined ? String(err.path) : '',
  };
}
