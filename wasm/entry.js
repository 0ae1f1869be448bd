// createDecoder and createWorkerDecoder, built once per entry point from the entry's way of
// finding the .wasm (loadModule) and of starting a worker (spawnWorker).
import { createDecoderFromModule, RigDecodeError } from './core.js';
import { createWorkerPool } from './pool.js';

const MAX_WORKERS = 64;

function workerCount(requested, hardwareConcurrency) {
  if (requested === undefined) {
    // Half the cores (at most 4): the other half renders and runs the page.
    return Math.max(1, Math.min(4, Math.ceil((hardwareConcurrency || 2) / 2)));
  }
  if (!Number.isInteger(requested) || requested < 1 || requested > MAX_WORKERS) {
    throw new RigDecodeError('INVALID_ARGUMENT', '', `workers must be an integer from 1 to ${MAX_WORKERS}, got ${requested}`);
  }
  return requested;
}

/**
 * @param loadModule(options) -> Promise<{ module, variant }>
 * @param spawnWorker(workerUrl | undefined) -> { port, label }
 * @param hardwareConcurrency cores of this machine (for the default pool size)
 */
export function entryPoints({ loadModule, spawnWorker, hardwareConcurrency }) {
  /** A decoder on this thread. Options: DecoderOptions (docs/npm.md). */
  async function createDecoder(options = {}) {
    const { module, variant } = await loadModule(options);
    return createDecoderFromModule(module, variant, options);
  }

  /** A pool of decoder workers. Options: DecoderOptions plus { workers, workerUrl }. */
  async function createWorkerDecoder(options = {}) {
    const { workers, workerUrl, wasmUrl, wasmBinary, wasmModule, simd, ...decoderOptions } = options;
    const size = workerCount(workers, hardwareConcurrency);
    const { module, variant } = await loadModule({ wasmUrl, wasmBinary, wasmModule, simd });
    return createWorkerPool({ module, variant, size, spawn: () => spawnWorker(workerUrl), decoderOptions });
  }

  return { createDecoder, createWorkerDecoder };
}
