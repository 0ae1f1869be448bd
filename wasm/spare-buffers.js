// Buffers handed back with release() for the next copies out of WASM memory (segment.toArrays()
// and the arena copy of a worker's reply). Writing into memory the process has written before
// is cheaper than into a new ArrayBuffer, whose pages the engine must first get from the system
// and zero: in Chromium about 2.3 ns a byte here, more than the decode of the segment itself
// (bench/README-wasm.md, "Reply buffers handed back"). Only this file knows the reuse policy.

/** Buffers a decoder (or a worker) keeps for reuse; the oldest goes when one more comes. */
export const SPARE_BUFFER_LIMIT = 4;
// A spare is used for a copy that needs at least 1/MAX_SLACK of it, so that a small segment's copy
// does not hold on to a large buffer.
const MAX_SLACK = 4;

export class SpareBuffers {
  #buffers = [];
  #limit;

  /** Keeps at most `limit` buffers (a pool waiting to send them on keeps one set per worker). */
  constructor(limit = SPARE_BUFFER_LIMIT) {
    this.#limit = limit;
  }

  /** Keeps `buffer` (detached from every view of the caller's: see detachBuffer). */
  put(buffer) {
    if (this.#buffers.length >= this.#limit) this.#buffers.shift();
    this.#buffers.push(buffer);
  }

  /** The smallest kept buffer of at least `bytes` bytes (and not much more), taken out; null
   *  when none fits. */
  take(bytes) {
    let best = -1;
    this.#buffers.forEach((buffer, index) => {
      if (buffer.byteLength >= bytes && buffer.byteLength <= bytes * MAX_SLACK &&
          (best < 0 || buffer.byteLength < this.#buffers[best].byteLength)) best = index;
    });
    return best < 0 ? null : this.#buffers.splice(best, 1)[0];
  }

  /** Up to `count` kept buffers, the oldest first, taken out (to send them on). */
  takeOldest(count) {
    return this.#buffers.splice(0, count);
  }

  /** Buffers kept now. */
  get count() { return this.#buffers.length; }

  clear() { this.#buffers.length = 0; }
}

/**
 * The ArrayBuffer of `arrays` (a SegmentArrays: an object with `rigs` and an ArrayBuffer `buffer`),
 * or `arrays` itself when it is an ArrayBuffer; null for an empty or already detached one. Throws
 * a TypeError naming `who` for anything else.
 */
export function releasedBuffer(arrays, who) {
  const buffer = arrays instanceof ArrayBuffer ? arrays
    : arrays && Array.isArray(arrays.rigs) && arrays.buffer instanceof ArrayBuffer ? arrays.buffer : null;
  if (!buffer) {
    throw new TypeError(`rigstream: ${who} takes a SegmentArrays (from segment.toArrays() or a worker decode) or its ArrayBuffer`);
  }
  return buffer.byteLength === 0 ? null : buffer;
}

/**
 * Moves the memory of `buffer` into a new ArrayBuffer that only the caller holds: every view of
 * the old one is detached (length 0), so a released copy can never show a later segment's data.
 * Throws a TypeError naming `who` for a buffer that cannot be detached (a WebAssembly memory, a
 * pooled Node.js Buffer), which the engine would copy instead.
 */
export function detachBuffer(buffer, who) {
  const moved = structuredClone(buffer, { transfer: [buffer] });
  if (buffer.byteLength !== 0) {
    throw new TypeError(`rigstream: ${who} got a buffer that cannot be detached (WebAssembly memory or a shared pool); release copies from toArrays() or a worker decode only`);
  }
  return moved;
}

/** A view of the first `count` floats of `spare` holding `source`; the bytes after it are zeroed,
 *  so a reused buffer carries nothing of the segment it held before. */
export function copyIntoSpare(spare, source) {
  const floats = new Float32Array(spare, 0, source.length);
  floats.set(source);
  new Uint8Array(spare, source.byteLength).fill(0);
  return floats;
}
