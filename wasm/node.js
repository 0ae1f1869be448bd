// rigstream under Node.js (the `node` condition): the .wasm is read from the package folder and
// workers are worker_threads. Same API as the browser entry (index.js).
import { availableParallelism } from 'node:os';
import { Worker } from 'node:worker_threads';
import { entryPoints } from './entry.js';
import { loadModule } from './load-node.js';
import { workerError } from './pool.js';

export * from './common.js';

function spawnWorker(workerUrl) {
  const url = workerUrl ? new URL(workerUrl, import.meta.url) : new URL('./worker-node.js', import.meta.url);
  const worker = new Worker(url);
  const label = url.href;
  return {
    label,
    port: {
      post: (message, transfer) => worker.postMessage(message, transfer),
      onMessage: (fn) => worker.on('message', fn),
      onError: (fn) => {
        worker.on('error', (error) => fn(workerError(label, error && error.message)));
        worker.on('exit', (code) => fn(workerError(label, `it exited with code ${code}`)));
      },
      terminate: () => worker.terminate(),
    },
  };
}

export const { createDecoder, createWorkerDecoder } = entryPoints({
  loadModule,
  spawnWorker,
  hardwareConcurrency: availableParallelism(),
});
