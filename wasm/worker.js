// rigstream/worker — module worker entry: decodes segments off the main thread.
//
// Start it with createWorkerDecoder() from 'rigstream' (or new Worker(url, { type: 'module' }) /
// Node's worker_threads). Protocol, one reply per request, matched by `id`:
//   { id, op: 'init', options }   -> { id, ok: true, result: { variant } }   (must come first)
//   { id, op: 'decode', input }   -> { id, ok: true, result: SegmentArrays } (arrays transferred)
//   any failure                   -> { id, ok: false, error: { name, code, path, detail, message } }
// A SegmentArrays is segment.toArrays(): all rig arrays view one ArrayBuffer, which is transferred,
// so no WASM memory is shared and nothing stays allocated in the worker after a reply.

import { createDecoder } from './index.js';

let decoderPromise = null;

function describe(error) {
  return {
    name: error && error.name ? error.name : 'Error',
    code: error && error.code,
    path: error && error.path,
    detail: error && error.detail,
    message: error && error.message ? error.message : String(error),
  };
}

async function handle(message) {
  if (message.op === 'init') {
    if (decoderPromise) throw new Error('rigstream worker: init was already sent');
    decoderPromise = createDecoder(message.options || {});
    const decoder = await decoderPromise;
    return { result: { variant: decoder.variant }, transfer: [] };
  }
  if (message.op === 'decode') {
    if (!decoderPromise) throw new Error('rigstream worker: send init before decode');
    const decoder = await decoderPromise;
    const segment = decoder.decode(message.input);
    try {
      const result = segment.toArrays();
      return { result, transfer: [result.buffer] };
    } finally {
      segment.free();
    }
  }
  throw new Error(`rigstream worker: unknown op ${JSON.stringify(message.op)}`);
}

function serve(post) {
  return async (message) => {
    try {
      const { result, transfer } = await handle(message);
      post({ id: message.id, ok: true, result }, transfer);
    } catch (error) {
      post({ id: message.id, ok: false, error: describe(error) }, []);
    }
  };
}

const inBrowserWorker = typeof self !== 'undefined' && typeof WorkerGlobalScope !== 'undefined' &&
  self instanceof WorkerGlobalScope;  // eslint-disable-line no-undef

if (inBrowserWorker) {
  const onMessage = serve((reply, transfer) => self.postMessage(reply, transfer));
  self.addEventListener('message', (event) => onMessage(event.data));
} else if (typeof process !== 'undefined' && process.versions && process.versions.node) {
  const { isMainThread, parentPort } = await import('node:worker_threads');
  if (!isMainThread && parentPort) {
    parentPort.on('message', serve((reply, transfer) => parentPort.postMessage(reply, transfer)));
  }
}
