// A worker for tests/node/worker.test.mjs: it answers init as the package's worker does and each
// decode with the malformed reply its input names, which the pool must refuse (not crash on).
// Every reply starts as a good one packed by the package itself (packed.js) and is then broken.
import { parentPort } from 'node:worker_threads';
import { packSegmentArrays } from '../../../dist/packed.js';
import { RIG_TABLE } from '../../../dist/constants.js';

const HEADER = 3;  // numbers before the first rig row (packed.js)
function goodReply() {
  const buffer = new ArrayBuffer(8);
  const empty = new Float32Array(buffer, 0, 0);
  const rig = {
    id: 'a', type: 'b', name: 'c', startFrame: 0, endFrame: 29, frameCount: 30, numRot: 0, numOff: 0, numLen: 0,
    fields: ['loc'], loc: new Float32Array(buffer, 0, 2), boneRot: empty, boneOff: empty, boneLen: empty,
  };
  return packSegmentArrays({ version: '0.3.0', startFrame: 0, endFrame: 29, fps: 30, rigs: [rig], errors: [], buffer });
}
const withNumber = (column, value) => () => {
  const reply = goodReply();
  reply.numbers[HEADER + column] = value;
  return reply;
};
const replies = {
  empty: () => ({}),
  'no numbers': () => ({ ...goodReply(), numbers: undefined }),
  'half a rig': () => ({ ...goodReply(), numbers: goodReply().numbers.subarray(0, HEADER + 5) }),
  'a number for a string': () => ({ ...goodReply(), strings: ['0.3.0', 7] }),
  'a view past the buffer': withNumber(RIG_TABLE.fieldOffsets, 1),
  'a fractional offset': withNumber(RIG_TABLE.fieldOffsets, 0.5),
  'strings past the text': withNumber(RIG_TABLE.stringLengths, 5),
  'text left over': () => ({ ...goodReply(), strings: ['0.3.0', 'abcd'] }),
  'a good one': goodReply,
};

parentPort.on('message', (message) => {
  if (message.op === 'init') {
    parentPort.postMessage({ id: message.id, ok: true, result: { variant: message.variant } });
    return;
  }
  parentPort.postMessage({ id: message.id, ok: true, result: replies[message.input]() });
});
