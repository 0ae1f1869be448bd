// Buffers handed back with release() for the next copies out of WASM memory (segment.toArrays()
// and a worker's reply, which is made of it). Writing into memory the process has written before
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

  /** Keeps `buffer` (detached from every view of the caller's: see reclaimBuffer). */
  put(buffer) {
    if (this.#buffers.length >= SPARE_BUFFER_LIMIT) this.#buffers.shift();
    this.#buffers.push(buffer);
  }

  /** A kept buffer of at least `bytes` bytes (and not much more), taken out; null when none fits. */
  take(bytes) {
    const index = this.#buffers.findIndex((buffer) => buffer.byteLength >= bytes && buffer.byteLength <= bytes * MAX_SLACK);
    return index < 0 ? null : this.#buffers.splice(index, 1)[0];
  }

  /** Buffers kept now. */
  get count() { return this.#buffers.length; }

  clear() { this.#buffers.length = 0; }
}

/**
 * The memory of `arrays.buffer` (a SegmentArrays), or of `arrays` when it is an ArrayBuffer, moved
 * into a new ArrayBuffer that only the caller of this function holds: every view the owner kept is
 * detached (length 0), so a released copy can never show the data of a later segment. Null when
 * there is nothing to reuse (an empty or already detached buffer). Throws a TypeError naming
 * `who` for anything else.
 */
export function reclaimBuffer(arrays, who) {
  const buffer = arrays instanceof ArrayBuffer ? arrays : arrays && arrays.buffer;
  if (!(buffer instanceof ArrayBuffer)) {
    throw new TypeError(`rigstream: ${who} takes a SegmentArrays (from segment.toArrays() or a worker decode) or its ArrayBuffer`);
  }
  if (buffer.byteLength === 0) return null;
  return structuredClone(buffer, { transfer: [buffer] });
}
