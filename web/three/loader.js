// RigLoader: a three.js Loader for rig JSON segments. Fetches with progress (the LoadingManager,
// path, request headers and onProgress work as with three's own loaders) and decodes with the rigstream WASM decoder in a module worker, falling back to the main thread
// when workers are unavailable.
import * as THREE from 'three';
import { describeError } from './decode-core.js';

/** Error of a segment that could not be loaded or decoded: `code` is the decoder's error code
 *  name (e.g. "ZFP_TRUNCATED") or "HTTP_<status>" / "NETWORK" / "WORKER", `path` the JSON path
 *  inside the segment ('' when none), `url` the segment. `message` already names the path. */
export class RigLoadError extends Error {
  constructor({ message, code, path = '', url = '' }) {
    super(message);
    this.name = 'RigLoadError';
    this.code = code;
    this.path = path;
    this.url = url;
  }
}

export class RigLoader extends THREE.Loader {
  /** @param manager THREE.LoadingManager @param options {worker: boolean (default true)} */
  constructor(manager, options = {}) {
    super(manager);
    this.useWorker = options.worker !== false && typeof Worker !== 'undefined';
    this._worker = null;
    this._workerReady = null;
    this._pending = new Map();
    this._nextId = 1;
  }

  /** three.js style: onLoad(segment), onProgress({loaded, total, lengthComputable}), onError(err).
   *  Honours the LoadingManager (resolveURL, itemStart/End/Error), setPath, setRequestHeader and
   *  setWithCredentials like three's own loaders; works wherever fetch does (pages, workers, Node). */
  load(url, onLoad, onProgress, onError) {
    const resolved = this.manager.resolveURL(this.path + url);
    this.manager.itemStart(resolved);
    fetchWithProgress(resolved, this.requestHeader, this.withCredentials, onProgress)
      .then((bytes) => this.parseAsync(bytes))
      .then((segment) => {
        onLoad(segment);
        this.manager.itemEnd(resolved);
      }, (err) => {
        if (err && !err.url) err.url = resolved;
        if (onError) onError(err); else console.error(err);
        this.manager.itemError(resolved);
        this.manager.itemEnd(resolved);
      });
  }

  /** Decodes `data` (ArrayBuffer, Uint8Array or string): callbacks onLoad(segment), onError. */
  parse(data, onLoad, onError) {
    this.parseAsync(data).then(onLoad, onError || ((e) => console.error(e)));
  }

  /** Promise form of parse. The buffer of an ArrayBuffer/Uint8Array argument is transferred to
   *  the worker (detached) when a worker is used. */
  async parseAsync(data) {
    let bytes = typeof data === 'string' ? new TextEncoder().encode(data)
      : data instanceof ArrayBuffer ? new Uint8Array(data) : data;
    if (!(bytes instanceof Uint8Array)) throw new TypeError('RigLoader.parse: expected ArrayBuffer, Uint8Array or string');
    if (this.useWorker) {
      const worker = await this._startWorker();
      if (worker) return this._decodeInWorker(worker, bytes);
    }
    const { decodeToPlain } = await import('./decode-core.js');
    try {
      return await decodeToPlain(bytes);
    } catch (err) {
      throw new RigLoadError(describeError(err));
    }
  }

  /** Terminates the worker; pending decodes reject. */
  dispose() {
    if (this._worker) this._worker.terminate();
    this._worker = null;
    this._workerReady = null;
    for (const { reject } of this._pending.values()) reject(new RigLoadError({ message: 'loader disposed', code: 'DISPOSED' }));
    this._pending.clear();
  }

  // Resolves to a ready worker, or null when it cannot start (e.g. bare imports unresolvable in
  // workers, which do not see the page's import map): then decoding falls back to this thread.
  _startWorker() {
    if (this._workerReady) return this._workerReady;
    this._workerReady = new Promise((resolve) => {
      let worker;
      try {
        worker = new Worker(new URL('./decode-worker.js', import.meta.url), { type: 'module' });
      } catch (err) {
        resolve(null);
        return;
      }
      const timer = setTimeout(() => { worker.terminate(); resolve(null); }, 10000);
      worker.onerror = (event) => {
        event.preventDefault();
        clearTimeout(timer);
        worker.terminate();
        this._failPending('decoder worker failed');
        this._worker = null;
        this._workerReady = null;
        this.useWorker = false;   // later decodes run on this thread
        resolve(null);
      };
      worker.onmessage = (event) => {
        const msg = event.data;
        if (msg && msg.ready) { clearTimeout(timer); this._worker = worker; resolve(worker); return; }
        const pending = this._pending.get(msg.id);
        if (!pending) return;
        this._pending.delete(msg.id);
        if (msg.error) pending.reject(new RigLoadError(msg.error));
        else pending.resolve(msg.segment);
      };
    });
    return this._workerReady;
  }

  _decodeInWorker(worker, bytes) {
    const id = this._nextId++;
    // Transfer a private copy unless the view spans its whole buffer (then transfer it directly).
    const owned = bytes.byteOffset === 0 && bytes.byteLength === bytes.buffer.byteLength ? bytes : bytes.slice();
    return new Promise((resolve, reject) => {
      this._pending.set(id, { resolve, reject });
      worker.postMessage({ id, bytes: owned.buffer }, [owned.buffer]);
    });
  }

  _failPending(message) {
    for (const { reject } of this._pending.values()) reject(new RigLoadError({ message, code: 'WORKER' }));
    this._pending.clear();
  }
}

const MAX_SEGMENT_BYTES = 256 * 1024 * 1024;

// fetch with progress callbacks while the body streams in; HTTP errors become RigLoadError.
async function fetchWithProgress(url, headers, withCredentials, onProgress) {
  let response;
  try {
    response = await fetch(url, { headers: new Headers(headers || {}), credentials: withCredentials ? 'include' : 'same-origin' });
  } catch (err) {
    throw new RigLoadError({ message: `cannot fetch ${url}: ${err.message}`, code: 'NETWORK', url });
  }
  if (!response.ok) throw new RigLoadError({ message: `HTTP ${response.status} ${response.statusText || ''}`.trim(), code: `HTTP_${response.status}`, url });
  const total = Number(response.headers.get('content-length')) || 0;
  if (total > MAX_SEGMENT_BYTES) throw new RigLoadError({ message: `segment larger than ${MAX_SEGMENT_BYTES} bytes`, code: 'TOO_LARGE', url });
  if (!response.body || !onProgress) return new Uint8Array(await response.arrayBuffer());
  const reader = response.body.getReader();
  const chunks = [];
  let loaded = 0;
  for (;;) {
    const { done, value } = await reader.read();
    if (done) break;
    loaded += value.length;
    if (loaded > MAX_SEGMENT_BYTES) { reader.cancel(); throw new RigLoadError({ message: `segment larger than ${MAX_SEGMENT_BYTES} bytes`, code: 'TOO_LARGE', url }); }
    chunks.push(value);
    onProgress({ loaded, total, lengthComputable: total > 0 });
  }
  const bytes = new Uint8Array(loaded);
  let at = 0;
  for (const c of chunks) { bytes.set(c, at); at += c.length; }
  return bytes;
}
