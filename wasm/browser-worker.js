// Starting a browser module Worker behind the pool's port interface (pool.js). The default
// worker is referenced with the literal `new Worker(new URL('./worker.js', import.meta.url), …)`
// that Vite and webpack 5 recognise: they bundle worker.js as a worker entry and rewrite the URL.
import { workerError } from './pool.js';

/** Starts the package's worker, or the script at `workerUrl` (a bundle of 'rigstream/worker'). */
export function spawnBrowserWorker(workerUrl) {
  const worker = workerUrl
    ? new Worker(new URL(workerUrl, location.href), { type: 'module' })
    : new Worker(new URL('./worker.js', import.meta.url), { type: 'module' });
  const label = workerUrl ? String(workerUrl) : 'rigstream/worker';
  return {
    label,
    port: {
      post: (message, transfer) => worker.postMessage(message, transfer),
      onMessage: (fn) => worker.addEventListener('message', (event) => fn(event.data)),
      onError: (fn) => {
        worker.addEventListener('error', (event) => {
          if (event.preventDefault) event.preventDefault();
          fn(workerError(label, event.message));
        });
        worker.addEventListener('messageerror', () => fn(workerError(label, 'a message could not be deserialised')));
      },
      terminate: () => worker.terminate(),
    },
  };
}

/** navigator.hardwareConcurrency where there is one. */
export const browserCores = typeof navigator !== 'undefined' ? navigator.hardwareConcurrency : 2;
