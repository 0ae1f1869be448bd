// A worker for bench/pool-decode.mjs --echo: it speaks the package's worker protocol
// (wasm/worker-serve.js) but does not decode. The first input is decoded once, for real, to get
// the shape of a reply; every decode is then answered with a fresh copy of that SegmentArrays
// (one new buffer, the same views), packed as the package's worker packs it, so a pool of these
// costs everything a decode costs except the decode itself: the file read and transfer, both
// messages, the reply's copy, packing and unpacking.
import { parentPort } from 'node:worker_threads';
import { createDecoder } from 'rigstream';
import { packSegmentArrays } from '../dist/packed.js';

const decoderPromise = createDecoder();
let template = null;

function freshCopy(arrays) {
  const buffer = arrays.buffer.slice(0);
  const view = (array) => new Float32Array(buffer, array.byteOffset, array.length);
  return {
    ...arrays,
    buffer,
    errors: arrays.errors.map((error) => ({ ...error })),
    rigs: arrays.rigs.map((rig) => ({
      ...rig, fields: [...rig.fields],
      loc: view(rig.loc), boneRot: view(rig.boneRot), boneOff: view(rig.boneOff), boneLen: view(rig.boneLen),
    })),
  };
}

parentPort.on('message', async (message) => {
  if (message.op === 'init') {
    parentPort.postMessage({ id: message.id, ok: true, result: { variant: message.variant } });
    return;
  }
  if (!template) {
    const segment = (await decoderPromise).decode(message.input);
    template = segment.toArrays();
    segment.free();
  }
  const result = packSegmentArrays(freshCopy(template));
  parentPort.postMessage({ id: message.id, ok: true, result }, [result.buffer]);
});
