// A worker for tests/node/worker.test.mjs: it answers init as the package's worker does and each
// decode with the malformed reply its input names, which the pool must refuse (not crash on).
import { parentPort } from 'node:worker_threads';

const rigNumbers = (offset, length) => [0, 29, 0, 0, 0, 1, offset, length, 0, 0, 0, 0, 0, 0];
const replies = {
  empty: () => ({}),
  'no numbers': () => ({ buffer: new ArrayBuffer(8), strings: ['0.3.0'], errors: [] }),
  'half a rig': () => ({ buffer: new ArrayBuffer(8), numbers: new Float64Array(3 + 5), strings: ['0.3.0', 'a', 'b', 'c'], errors: [] }),
  'a number for a string': () => ({ buffer: new ArrayBuffer(8), numbers: new Float64Array([0, 29, 30, ...rigNumbers(0, 2)]), strings: ['0.3.0', 'a', 7, 'c'], errors: [] }),
  'a view past the buffer': () => ({ buffer: new ArrayBuffer(8), numbers: new Float64Array([0, 29, 30, ...rigNumbers(1, 2)]), strings: ['0.3.0', 'a', 'b', 'c'], errors: [] }),
  'a fractional offset': () => ({ buffer: new ArrayBuffer(8), numbers: new Float64Array([0, 29, 30, ...rigNumbers(0.5, 1)]), strings: ['0.3.0', 'a', 'b', 'c'], errors: [] }),
  'a good one': () => ({ buffer: new ArrayBuffer(8), numbers: new Float64Array([0, 29, 30, ...rigNumbers(0, 2)]), strings: ['0.3.0', 'a', 'b', 'c'], errors: [] }),
};

parentPort.on('message', (message) => {
  if (message.op === 'init') {
    parentPort.postMessage({ id: message.id, ok: true, result: { variant: message.variant } });
    return;
  }
  parentPort.postMessage({ id: message.id, ok: true, result: replies[message.input]() });
});
