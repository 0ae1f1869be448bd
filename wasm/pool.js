// The main-thread side of the worker protocol (worker-serve.js): a pool of decoder workers.
// Every worker gets the module the main thread compiled; each decode goes to the worker with the
// least input bytes pending, and its result comes back as one transferred ArrayBuffer (packed.js).
import { RigDecodeError, SegmentFreedError } from './core.js';
import { unpackSegmentArrays } from './packed.js';
import { SPARE_BUFFER_LIMIT, SpareBuffers, releasedBuffer, detachBuffer } from './spare-buffers.js';

// Released buffers ride along with the next decode requests, a few per request (more than one,
// so that workers catch up after a burst of releases).
const SPARES_PER_REQUEST = 2;

function reviveError(error) {
  if (error.name === 'RigDecodeError') return new RigDecodeError(error.code, error.path || '', error.detail || error.message);
  const revived = new Error(error.message);
  revived.name = error.name;
  if (error.code !== undefined) revived.code = error.code;
  return revived;
}

function inputBytes(input) {
  if (typeof input === 'string') return input.length;
  return input && typeof input.byteLength === 'number' ? input.byteLength : 0;
}

// What may be transferred instead of copied: an ArrayBuffer, or a view spanning its whole buffer.
function transferable(input) {
  if (input instanceof ArrayBuffer) return [input];
  if (ArrayBuffer.isView(input) && input.byteOffset === 0 && input.byteLength === input.buffer.byteLength &&
      input.buffer instanceof ArrayBuffer) return [input.buffer];
  return [];
}

// The decode options a worker applies (decoder.decode()'s), without the ones left undefined:
// the worker checks them, so a bad one rejects like a bad input.
function decodeOptions(options) {
  const out = {};
  for (const [name, value] of Object.entries(options)) if (value !== undefined) out[name] = value;
  return out;
}

// One worker: its port (post/onMessage/onError/terminate), its requests and pending bytes.
class PoolWorker {
  constructor(port, label) {
    this.port = port;
    this.label = label;
    this.requests = new Map();  // id -> { resolve, reject, bytes, unpack }
    this.pendingBytes = 0;
    this.broken = null;
    port.onMessage((message) => this.#reply(message));
    port.onError((error) => this.fail(error));
  }

  // Resolves to the reply's result, through unpack(result) when given.
  call(id, message, transfer, bytes, unpack) {
    return new Promise((resolve, reject) => {
      if (this.broken) { reject(this.broken); return; }
      this.requests.set(id, { resolve, reject, bytes, unpack });
      this.pendingBytes += bytes;
      this.port.post({ id, ...message }, transfer);
    });
  }

  #reply(message) {
    const request = message && this.requests.get(message.id);
    if (!request) return;
    this.requests.delete(message.id);
    this.pendingBytes -= request.bytes;
    if (!message.ok) {
      request.reject(reviveError(message.error));
      return;
    }
    try {
      request.resolve(request.unpack ? request.unpack(message.result) : message.result);
    } catch (error) {
      request.reject(error);
    }
  }

  fail(error) {
    this.broken = this.broken || error;
    for (const { reject } of this.requests.values()) reject(this.broken);
    this.requests.clear();
    this.pendingBytes = 0;
  }
}

/** The error of a worker that would not start or died: where it came from and what to do. */
export function workerError(label, detail) {
  const error = new Error(`rigstream: the decoder worker ${label} failed (${detail || 'no detail: the script did not load or threw while loading'}). ` +
    "If your bundler did not emit the worker, bundle 'rigstream/worker' as a worker entry and pass { workerUrl }, " +
    'or decode on this thread with createDecoder().');
  error.name = 'RigWorkerError';
  error.code = 'WORKER';
  return error;
}

/**
 * Starts `size` workers with spawn(index) -> { port, label } and initialises each with the
 * compiled `module`. Resolves to the pool once every worker is ready; rejects (and stops them
 * all) when one cannot start.
 */
export async function createWorkerPool({ module, variant, size, spawn, decoderOptions }) {
  let nextId = 1;
  const workers = [];
  for (let i = 0; i < size; i++) {
    const { port, label } = spawn(i);
    workers.push(new PoolWorker(port, label));
  }
  const stopAll = () => workers.forEach((w) => w.port.terminate());
  try {
    await Promise.all(workers.map((w) => w.call(nextId++, { op: 'init', module, variant, options: decoderOptions }, [], 0)));
  } catch (error) {
    stopAll();
    throw error;
  }
  let terminated = null;
  const released = new SpareBuffers(SPARE_BUFFER_LIMIT * size);  // handed back with release(), for the workers' next replies
  return {
    /** 'simd' or 'scalar': the module the workers run. */
    variant,
    /** Number of workers. */
    size,
    /** Decodes waiting or running in the workers. */
    get pending() { return workers.reduce((n, w) => n + w.requests.size, 0); },
    /** Decodes waiting or running in each worker, in worker order (how the load is spread). */
    get pendingPerWorker() { return workers.map((w) => w.requests.size); },
    /**
     * Decodes one segment in the least busy worker; resolves to a SegmentArrays copy (one
     * transferred buffer). `transfer: true` hands the input's ArrayBuffer over instead of
     * copying it (the caller's buffer is detached); `fields`, `rigs` and `partial` are the
     * options of decoder.decode(), applied in the worker (the copy holds only what was decoded).
     */
    decode(input, { transfer = false, fields, rigs, partial } = {}) {
      if (terminated) return Promise.reject(terminated);
      const live = workers.filter((w) => !w.broken);
      if (!live.length) return Promise.reject(workers[0].broken);
      const target = live.reduce((best, w) => (w.pendingBytes < best.pendingBytes ? w : best));
      const message = { op: 'decode', input, options: decodeOptions({ fields, rigs, partial }) };
      const transferList = transfer ? transferable(input) : [];
      if (transferList.length) message.returnInput = true;  // freed here, where it was allocated
      if (released.count) {
        message.spares = released.takeOldest(SPARES_PER_REQUEST);
        transferList.push(...message.spares);
      }
      return target.call(nextId++, message, transferList, Math.max(1, inputBytes(input)), unpackSegmentArrays);
    },
    /**
     * Hands the buffer of a decode's SegmentArrays (or that ArrayBuffer) back to the workers, which
     * write later results into it instead of new memory. Every view of the copy is detached
     * (length 0) at once; an empty or detached buffer is ignored, and after terminate() nothing
     * is taken (the copy stays usable). At most SPARE_BUFFER_LIMIT per worker wait here for a
     * decode to carry them.
     */
    release(arrays) {
      const buffer = releasedBuffer(arrays, 'pool.release()');
      if (buffer && !terminated) released.put(detachBuffer(buffer, 'pool.release()'));
    },
    /** Stops every worker; pending and later decodes reject with SegmentFreedError. */
    terminate() {
      terminated = terminated || new SegmentFreedError('the worker decoder was terminated');
      released.clear();
      for (const w of workers) w.fail(terminated);
      stopAll();
    },
  };
}
