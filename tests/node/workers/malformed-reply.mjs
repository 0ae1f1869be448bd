// A worker for tests/node/worker.test.mjs: it answers init as the package's worker does and each
// decode with the malformed reply its input names, which the pool must refuse (not crash on).
// Every reply starts as a good one packed by the package itself (packed.js) and is then broken.
import { parentPort } from 'node:worker_threads';
import { HEADER_NUMBERS, packSegmentArrays } from '../../../dist/packed.js';
import { RIG_TABLE } from '../../../dist/constants.js';

// One rig of one frame with its location decoded (3 floats) and nothing else.
function goodReply() {
  const buffer = new ArrayBuffer(16);
  const empty = new Float32Array(buffer, 0, 0);
  const rig = {
    id: 'a', type: 'b', name: 'c', startFrame: 7, endFrame: 7, frameCount: 1, numRot: 0, numOff: 0, numLen: 0,
    fields: ['loc'], loc: new Float32Array(buffer, 0, 3), boneRot: empty, boneOff: empty, boneLen: empty,
  };
  return packSegmentArrays({ version: '0.3.0', startFrame: 7, endFrame: 7, fps: 30, rigs: [rig], errors: [], buffer });
}
const withNumber = (at, value) => () => {
  const reply = goodReply();
  reply.numbers[at] = value;
  return reply;
};
const rigColumn = (column) => HEADER_NUMBERS + column;
export const MALFORMED_KINDS = {
  empty: () => ({}),
  'no numbers': () => ({ ...goodReply(), numbers: undefined }),
  'half a rig': () => ({ ...goodReply(), numbers: goodReply().numbers.subarray(0, HEADER_NUMBERS + 5) }),
  'a number for a string': () => ({ ...goodReply(), strings: ['0.3.0', 7] }),
  'a view past the buffer': withNumber(rigColumn(RIG_TABLE.fieldOffsets), 2),
  'a fractional offset': withNumber(rigColumn(RIG_TABLE.fieldOffsets), 0.5),
  'strings past the text': withNumber(rigColumn(RIG_TABLE.stringLengths), 5),
  'text left over': () => ({ ...goodReply(), strings: ['0.3.0', 'abcd'] }),
  'a fractional frame': withNumber(rigColumn(RIG_TABLE.endFrame), 7.5),
  'frames backwards': withNumber(rigColumn(RIG_TABLE.startFrame), 8),
  'a negative joint count': withNumber(rigColumn(RIG_TABLE.nums), -1),
  'a mask out of range': withNumber(rigColumn(RIG_TABLE.decodedFields), 16),
  'a NaN mask': withNumber(rigColumn(RIG_TABLE.decodedFields), NaN),
  'values in a field left out': withNumber(rigColumn(RIG_TABLE.fieldCounts + 3), 1),
  'a count that does not fit the frames': withNumber(rigColumn(RIG_TABLE.fieldCounts), 2),
  'a NaN fps': withNumber(2, NaN),
  'header frames backwards': withNumber(1, 6),
  'an error that is not one': () => ({ ...goodReply(), errors: [42] }),
  'an error without a message': () => ({ ...goodReply(), errors: [{ id: null, code: 'X', path: '' }] }),
};
const replies = { ...MALFORMED_KINDS, 'a good one': goodReply };

parentPort?.on('message', (message) => {
  if (message.op === 'init') {
    parentPort.postMessage({ id: message.id, ok: true, result: { variant: message.variant } });
    return;
  }
  parentPort.postMessage({ id: message.id, ok: true, result: replies[message.input]() });
});
