// RigLoader: a three.js Loader for rig JSON segments. Fetches with progress (the LoadingManager,
// path, request headers and onProgress work as with three's own loaders) and decodes with an
// injected decoder (setDecoder) or the package's own: rigstream's worker pool, falling back to
// this thread when workers cannot start.
import * as THREE from 'three';
import { LIMIT_NAMES, DEFAULT_LIMITS, createDecoder, createWorkerDecoder } from 'rigstream';
import { RigLoadError, fetchBytes } from './fetch.js';

export { RigLoadError, fetchBytes };  // their home is fetch.js (no three.js there: the dashboard uses it)

export class RigLoader extends THREE.Loader {
  /** @param manager THREE.LoadingManager
   *  @param options { decoder: a decoder to use (see setDecoder), worker: boolean (default true:
   *    the package's worker pool, else a decoder on this thread), workers: pool size (default 1),
   *    limits: rigstream DecoderLimits (maxInputBytes also caps fetches), partial (default true:
   *    keep the rigs that decode, list the others in the result's `errors`), wasmUrl, wasmBinary,
   *    workerUrl: where the package's own decoder finds its files (docs/npm.md, "Bundlers") } */
  constructor(manager, options = {}) {
    super(manager);
    this.limits = checkedLimits(options.limits);
    this.maxSegmentBytes = this.limits.maxInputBytes ?? DEFAULT_LIMITS.maxInputBytes;
    this.useWorker = options.worker !== false && typeof Worker !== 'undefined';
    // Partial decodes by default: one corrupt rig stream loses that rig for that segment only,
    // listed in the result's `errors`, instead of every rig of the segment.
    this.partial = options.partial !== false;
    this.decoderOptions = {
      limits: this.limits, wasmUrl: options.wasmUrl, wasmBinary: options.wasmBinary,
      workerUrl: options.workerUrl, workers: options.workers ?? 1,
    };
    this._decoder = null;       // Promise of the decoder in use
    this._ownsDecoder = false;  // created here, so destroyed by dispose()
    if (options.decoder) this.setDecoder(options.decoder);
  }

  /** Decodes with `decoder` from now on, as GLTFLoader.setMeshoptDecoder does: a decoder of
   *  rigstream's createDecoder() (this thread) or createWorkerDecoder() (a worker pool), or
   *  anything whose decode(bytes) returns a Segment or a Promise of SegmentArrays. The loader does
   *  not destroy a decoder it was given. Returns this. */
  setDecoder(decoder) {
    if (!decoder || typeof decoder.decode !== 'function') throw new TypeError('RigLoader: setDecoder() needs an object with a decode(bytes) method (createDecoder() or createWorkerDecoder() of rigstream)');
    this._releaseOwnDecoder();
    this._decoder = Promise.resolve(decoder);
    return this;
  }

  /** three.js style: onLoad(segment), onProgress({loaded, total, lengthComputable}), onError(err).
   *  Honours the LoadingManager (resolveURL, itemStart/End/Error), setPath, setRequestHeader and
   *  setWithCredentials like three's own loaders; works wherever fetch does (pages, workers, Node).
   *  `request` {cache}: a fetch cache mode for this request only (SegmentTimeline revalidates
   *  segment names a restarted live stream reuses with 'no-cache'). */
  load(url, onLoad, onProgress, onError, request = {}) {
    const resolved = this.manager.resolveURL(this.path + url);
    this.manager.itemStart(resolved);
    const init = { headers: new Headers(this.requestHeader || {}), credentials: this.withCredentials ? 'include' : 'same-origin' };
    if (request && typeof request.cache === 'string') init.cache = request.cache;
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

  /** Promise form of load (resolves to the segment, rejects with RigLoadError); `request` as in load. */
  loadAsync(url, onProgress, request = {}) {
    return new Promise((resolve, reject) => this.load(url, resolve, onProgress, reject, request));
  }

  /** Decodes `data` (ArrayBuffer, Uint8Array or string): callbacks onLoad(segment), onError. */
  parse(data, onLoad, onError) {
    this.parseAsync(data).then(onLoad, onError || ((e) => console.error(e)));
  }

  /** Promise form of parse: resolves to a SegmentArrays copy (rigstream's segment.toArrays()
   *  shape), rejects with RigLoadError. When a worker decodes, the buffer of an ArrayBuffer or
   *  whole-buffer Uint8Array argument is transferred to it (detached here). */
  async parseAsync(data) {
    const bytes = typeof data === 'string' ? new TextEncoder().encode(data)
      : data instanceof ArrayBuffer ? new Uint8Array(data) : data;
    if (!(bytes instanceof Uint8Array)) throw new TypeError('RigLoader: parse() takes an ArrayBuffer, a Uint8Array or a string');
    const decoder = await this._getDecoder();
    try {
      const result = decoder.decode(bytes, { transfer: true, partial: this.partial });
      if (result && typeof result.then === 'function') return await result;
      try {
        return result.toArrays();
      } finally {
        result.free();
      }
    } catch (err) {
      throw loadError(err);
    }
  }

  /** Hands a result of parseAsync/loadAsync back to the decoder in use, whose later results
   *  reuse its buffer (rigstream's decoder.release()): once the decoder is ready (a microtask
   *  later), every view of `arrays` is detached (length 0). Nothing happens with a decoder
   *  without release(), after dispose(), or for what the decoder refuses (a warning then).
   *  SegmentTimeline calls it for each segment that leaves its cache. */
  release(arrays) {
    if (!arrays || !this._decoder) return;
    this._decoder.then((decoder) => {
      if (typeof decoder.release !== 'function') return;
      try {
        decoder.release(arrays);
      } catch (err) {
        console.warn(`RigLoader: release() ignored: ${err && err.message}`);
      }
    }, () => {});
  }

  /** Stops the decoder this loader created (workers terminate, pending decodes reject). */
  dispose() {
    this._releaseOwnDecoder();
    this._decoder = null;
  }

  _releaseOwnDecoder() {
    if (!this._ownsDecoder || !this._decoder) return;
    this._ownsDecoder = false;
    this._decoder.then((d) => (d.terminate ? d.terminate() : d.destroy()), () => {});
  }

  // The package's own decoder, made on first use: a worker pool, or (no workers, or they cannot
  // start) a decoder on this thread. A failure to load the decoder at all rejects every parse.
  _getDecoder() {
    if (!this._decoder) {
      this._ownsDecoder = true;
      this._decoder = this._createOwnDecoder();
      this._decoder.catch(() => { this._decoder = null; this._ownsDecoder = false; });  // retried next time
    }
    return this._decoder;
  }

  async _createOwnDecoder() {
    const { workerUrl, workers, ...options } = this.decoderOptions;
    if (this.useWorker) {
      try {
        return await createWorkerDecoder({ ...options, workerUrl, workers });
      } catch (err) {
        if (err && err.code !== 'WORKER') throw loadError(err);
        console.warn(`RigLoader: decoding on the main thread: ${err.message}`);
        this.useWorker = false;
      }
    }
    try {
      return await createDecoder(options);
    } catch (err) {
      throw loadError(err);
    }
  }
}

// Errors of this loader name it, as three's own loaders do ("RigLoader: ..."). A decoder's
// error keeps its code and JSON path; one without a code (a bug, not bad input) is INTERNAL.
function loadError(err) {
  if (err instanceof RigLoadError) return err;
  const message = err && err.message ? err.message : String(err);
  return new RigLoadError({
    message: `RigLoader: ${message}`,
    code: err && err.code !== undefined ? String(err.code) : 'INTERNAL',
    path: err && err.path ? String(err.path) : '',
    url: err && err.url ? String(err.url) : '',
  });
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

