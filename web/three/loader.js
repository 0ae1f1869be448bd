// RigLoader: a three.js Loader for rig JSON segments. Fetches with progress (the LoadingManager,
// path, request headers and onProgress work as with three's own loaders) and decodes with the rigstream WASM decoder in a module worker, falling back to the main thread
// when workers are unavailable.
import * as THREE from 'three';
import { LIMIT_NAMES } from 'rigstream';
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
  /** @param manager THREE.LoadingManager
   *  @param options { worker: boolean (default true),
   *    limits: rigstream DecoderLimits (default: the decoder's; maxInputBytes also caps fetches) } */
  constructor(manager, options = {}) {
    super(manager);
    this.limits = checkedLimits(options.limits);
    this.maxSegmentBytes = this.limits.maxInputBytes ?? MAX_SEGMENT_BYTES;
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
    const init = { headers: new Headers(this.requestHeader || {}), credentials: this.withCredentials ? 'include' : 'same-origin' };
    fetchBytes(resolved, { who: 'RigLoader', init, maxBytes: this.maxSegmentBytes, onProgress })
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
      return await decodeToPlain(bytes, this.limits);
    } catch (err) {
      throw loadError(describeError(err));
    }
  }

  /** Terminates the worker; pending decodes reject. */
  dispose() {
    if (this._worker) this._worker.terminate();
    this._worker = null;
    this._workerReady = null;
    for (const { reject } of this._pending.values()) reject(loadError({ message: 'loader disposed', code: 'DISPOSED' }));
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
        if (msg.error) pending.reject(loadError(msg.error));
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
      worker.postMessage({ id, bytes: owned.buffer, limits: this.limits }, [owned.buffer]);
    });
  }

  _failPending(message) {
    for (const { reject } of this._pending.values()) reject(loadError({ message, code: 'WORKER' }));
    this._pending.clear();
  }
}

// The decoder's default maxInputBytes: a bigger body could not be decoded anyway.
const MAX_SEGMENT_BYTES = 256 * 1024 * 1024;

// Errors of this loader name it, as three's own loaders do ("RigLoader: ...").
function loadError(init) {
  return new RigLoadError({ ...init, message: `RigLoader: ${init.message}` });
}

// A plain copy of the limits option, checked now so that a typo fails at construction rather
// than at the first decode (the decoder still range-checks each value against its C type).
function checkedLimits(limits) {
  if (limits === undefined) return {};
  if (limits === null || typeof limits !== 'object') throw new TypeError('RigLoader: options.limits must be an object');
  const out = {};
  for (const [name, value] of Object.entries(limits)) {
    if (!LIMIT_NAMES.includes(name)) throw new TypeError(`RigLoader: unknown limit ${name} (known: ${LIMIT_NAMES.join(', ')})`);
    if (!Number.isSafeInteger(value) || value < 0) throw new TypeError(`RigLoader: limits.${name} must be a non-negative integer, got ${value}`);
    out[name] = value;
  }
  return out;
}

/** Fetches `url` into a Uint8Array of at most `maxBytes`, streaming (with onProgress({loaded,
 *  total, lengthComputable}) when given) so that a body without Content-Length is cut at the cap.
 *  Failures are RigLoadError with code NETWORK, HTTP_<status> or TOO_LARGE and a message prefixed
 *  with `who` (the class doing the fetch). Shared by RigLoader and SegmentTimeline. */
export async function fetchBytes(url, { who, init = {}, maxBytes = MAX_SEGMENT_BYTES, onProgress } = {}) {
  const fail = (message, code) => new RigLoadError({ message: `${who}: ${message}`, code, url });
  let response;
  try {
    response = await fetch(url, init);
  } catch (err) {
    throw fail(`cannot fetch ${url}: ${err.message}`, 'NETWORK');
  }
  // A body that will not be read is cancelled, so that its connection is not held open.
  const discard = () => { if (response.body) response.body.cancel().catch(() => {}); };
  if (!response.ok) {
    discard();
    throw fail(`HTTP ${response.status}${response.statusText ? ` ${response.statusText}` : ''} for ${url}`, `HTTP_${response.status}`);
  }
  const tooLarge = () => fail(`${url}: larger than ${maxBytes} bytes`, 'TOO_LARGE');
  const total = Number(response.headers.get('content-length')) || 0;
  if (total > maxBytes) { discard(); throw tooLarge(); }
  if (!response.body) {                     // no stream to cut short: check once it is all here
    const bytes = new Uint8Array(await response.arrayBuffer());
    if (bytes.length > maxBytes) throw tooLarge();
    return bytes;
  }
  const reader = response.body.getReader();
  const chunks = [];
  let loaded = 0;
  for (;;) {
    const { done, value } = await reader.read();
    if (done) break;
    loaded += value.length;
    if (loaded > maxBytes) { reader.cancel().catch(() => {}); throw tooLarge(); }
    chunks.push(value);
    if (onProgress) onProgress({ loaded, total, lengthComputable: total > 0 });
  }
  const bytes = new Uint8Array(loaded);
  let at = 0;
  for (const c of chunks) { bytes.set(c, at); at += c.length; }
  return bytes;
}
