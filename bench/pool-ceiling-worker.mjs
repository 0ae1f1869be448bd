// A worker for bench/pool-decode.mjs --ceiling: it decodes its share of the match on its own, with
// no message per segment (given its files once, asked for the total once). It does what a pool
// worker and the main thread do for a segment together (read the file, decode into the packed
// reply, unpack it, count its values, release it), everything but the messages, one after the
// other on one thread, so n of these show what n workers reach without the pool's messages. With `mainThreadPath` it decodes as the main
// thread does instead (decode(), toArrays(), free(): Segment and Rig objects, and the
// memory.grow(0) of every free()).
import { isMainThread, parentPort, workerData } from 'node:worker_threads';
import { readFileSync } from 'node:fs';
import { createDecoder } from 'rigstream';
import { decodePacked } from '../dist/core.js';
import { unpackSegmentArrays } from '../dist/packed.js';
import { valueCount } from './process-stats.mjs';

if (!isMainThread && workerData && workerData.ceiling) {
  const { files, simd, release, warm, mainThreadPath } = workerData;
  const decoder = await createDecoder({ simd });
  const decodeBytes = mainThreadPath
    ? (input) => {
      const segment = decoder.decode(input);
      const arrays = segment.toArrays();
      segment.free();
      return arrays;
    }
    : (input) => unpackSegmentArrays(decodePacked(decoder, input));
  for (const file of files.slice(0, warm)) {
    const arrays = decodeBytes(readFileSync(file));
    if (release) decoder.release(arrays);
  }
  parentPort.postMessage({ ready: true });
  parentPort.once('message', () => {
    let values = 0, bytes = 0;
    for (const file of files) {
      const input = readFileSync(file);
      bytes += input.length;
      const arrays = decodeBytes(input);
      values += valueCount(arrays);
      if (release) decoder.release(arrays);
    }
    decoder.destroy();
    parentPort.postMessage({ values, bytes });
  });
}
