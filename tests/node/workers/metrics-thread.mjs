// A worker_threads worker of the metrics test: decodes the segment files it is sent with its own
// decoder, feeds its own MotionMetrics, and posts back only the figures (numbers, no positions).
import { parentPort, workerData } from 'node:worker_threads';
import { readFileSync } from 'node:fs';
import { createDecoder } from 'rigstream';

const decoder = await createDecoder({ simd: workerData.simd });
const metrics = decoder.createMetrics(workerData.options ?? {});
parentPort.on('message', (files) => {
  if (files === null) { decoder.destroy(); parentPort.close(); return; }
  for (const file of files) {
    const segment = decoder.decode(readFileSync(file));
    metrics.add(segment);
    segment.free();
  }
  parentPort.postMessage({ figures: metrics.figures(), json: metrics.json() });
});
