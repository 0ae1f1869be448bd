// Decoding shared by the worker and the main-thread fallback: the real WASM decoder of the
// `rigstream` package, with every array copied out of WASM memory (then seg.free()), so decoded
// segments are plain objects that outlive the decoder's memory and can be transferred.
import { createDecoder } from 'rigstream';

let decoderPromise = null;

/** The shared decoder instance of this thread (created on first use). */
export function sharedDecoder() {
  if (!decoderPromise) decoderPromise = createDecoder();
  return decoderPromise;
}

const FIELDS = ['loc', 'boneRot', 'boneOff', 'boneLen'];

/** Decodes rig JSON bytes into a plain segment {version,startFrame,endFrame,fps,rigs:[...]} whose
 *  Float32Arrays are owned copies. Throws the decoder's RigDecodeError (code, path) on bad input. */
export async function decodeToPlain(bytes) {
  const decoder = await sharedDecoder();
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
