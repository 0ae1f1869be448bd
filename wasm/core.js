// The decoder classes of the package (Decoder, Segment, Rig, MotionMetrics, errors) over an instantiated
// WebAssembly module (C ABI of include/rigstream/rigstream.h). Platform-free: the entry points
// (index.js for browsers and bundlers, node.js, inline.js) find the module, worker.js runs it off
// the main thread, and all of them build their decoders here.
//
// View lifetime (docs/npm.md): rig.loc / boneRot / boneOff / boneLen are Float32Array views of
// WASM memory, re-derived on every access from the current memory.buffer. A view you keep stays
// correct until the next decode() or free() on the same decoder (or a call of one of its
// MotionMetrics, which allocate in the same memory); after that it may be detached
// (length 0). It never shows another segment's data: free() detaches every outstanding view
// (memory.grow(0)) before the freed memory can be reused, and a freed segment's getters throw.

import { instantiate } from './runtime.js';
import { sampleRig } from './sample.js';
import { SpareBuffers, releasedBuffer, detachBuffer, copyIntoSpare } from './spare-buffers.js';
import { packDecodedSegment } from './packed.js';
import { FIELD_VALUES } from './field-values.js';  // sampling and posing need every field with values decoded
import { FIELD_NAMES, LIMITS, RIG_STRINGS, RIG_NUMS, RIG_TABLE, HUMANOID_JOINT_COUNT, METRICS_OPTIONS, RIG_FIGURES, TEAM_FIGURES, RIG_FIGURE_ROW, TEAM_FIGURE_ROW } from './constants.js';

const STRING_ID = RIG_STRINGS.id, STRING_TYPE = RIG_STRINGS.type, STRING_NAME = RIG_STRINGS.name;
const NUM_ROT = RIG_NUMS.numRot, NUM_OFF = RIG_NUMS.numOff, NUM_LEN = RIG_NUMS.numLen;
const RIG_STRING_COUNT = Object.keys(RIG_STRINGS).length;  // per rig in rs_segment_rig_strings, in index order
// Rig.fields for each mask of decoded fields (rs_rig_decoded_fields), made once.
const DECODED_FIELD_LISTS = Array.from({ length: 1 << FIELD_NAMES.length },
  (_, mask) => Object.freeze(FIELD_NAMES.filter((_, field) => mask & (1 << field))));
// Held by this module only: Decoder, Segment and Rig cannot be constructed from outside.
const INTERNAL = Symbol('rigstream.internal');
const POSITION_FLOATS = HUMANOID_JOINT_COUNT * 3;
const POSE_FLOATS = POSITION_FLOATS + HUMANOID_JOINT_COUNT * 4;  // rs_rig_pose: positions + world rotations
const ALL_FIELDS = (1 << FIELD_NAMES.length) - 1;  // rs_decoder_set_fields: every field
// Segment -> { core, pointer, state }: what MotionMetrics.add() needs of a segment, kept out of
// the segment's public surface.
const SEGMENT_HANDLES = new WeakMap();
// Decoder -> its Core while it lives: what decodePacked() (the worker's reply) needs, kept off the
// decoder's public surface.
const DECODER_CORES = new WeakMap();
const utf8Decoder = new TextDecoder('utf-8');
const utf8Encoder = new TextEncoder();

/** A segment could not be decoded: `code` is the C++ error code's name, `path` its JSON path. */
export class RigDecodeError extends Error {
  constructor(code, path, detail) {
    super(path ? `${path}: ${detail}` : detail);
    this.name = 'RigDecodeError';
    this.code = code;
    this.path = path;
    this.detail = detail;
  }
}

/** A freed segment (or a destroyed decoder) was used. */
export class SegmentFreedError extends Error {
  constructor(what) {
    super(`rigstream: ${what}`);
    this.name = 'SegmentFreedError';
    this.code = 'SEGMENT_FREED';
  }
}

function invalidArgument(detail) {
  return new RigDecodeError('INVALID_ARGUMENT', '', detail);
}

function asBytes(input) {
  if (input instanceof Uint8Array) return input;
  if (input instanceof ArrayBuffer) return new Uint8Array(input);
  if (ArrayBuffer.isView(input)) return new Uint8Array(input.buffer, input.byteOffset, input.byteLength);
  if (typeof SharedArrayBuffer !== 'undefined' && input instanceof SharedArrayBuffer) return new Uint8Array(input);
  throw invalidArgument(`decode() takes a Uint8Array, an ArrayBuffer or a string, not ${input === null ? 'null' : typeof input}`);
}

function namesOf(list, what) {
  if (list === undefined) return [];
  if (!Array.isArray(list) || !list.every((name) => typeof name === 'string' && !name.includes('\0'))) {
    throw invalidArgument(`decode option ${what} must be an array of strings without NUL characters`);
  }
  return list;
}

// The decode options of one call ({ fields, rigs, partial }) in the form the C decoder takes.
function decodeSettings(options) {
  if (options === undefined) options = {};
  if (options === null || typeof options !== 'object') throw invalidArgument('decode() options must be an object');
  const { fields, rigs, partial = false } = options;
  let mask = ALL_FIELDS;
  if (fields !== undefined) {
    if (!Array.isArray(fields)) throw invalidArgument(`decode option fields must be an array of ${FIELD_NAMES.join(', ')}`);
    mask = 0;
    for (const name of fields) {
      const index = FIELD_NAMES.indexOf(name);
      if (index < 0) throw invalidArgument(`decode option fields: unknown field ${JSON.stringify(name)} (fields are ${FIELD_NAMES.join(', ')})`);
      mask |= 1 << index;
    }
  }
  let ids = [], types = [];
  if (Array.isArray(rigs)) {
    ids = namesOf(rigs, 'rigs');
  } else if (rigs !== undefined) {
    if (rigs === null || typeof rigs !== 'object') throw invalidArgument('decode option rigs must be an array of ids or { ids, types }');
    ids = namesOf(rigs.ids, 'rigs.ids');
    types = namesOf(rigs.types, 'rigs.types');
  }
  if (typeof partial !== 'boolean') throw invalidArgument('decode option partial must be a boolean');
  return { mask, ids: ids.join('\0'), idCount: ids.length, types: types.join('\0'), typeCount: types.length, partial };
}

// The WASM instance, its C decoder handle and bookkeeping shared by a decoder's segments.
class Core {
  constructor(runtime, options) {
    this.x = runtime.exports;
    this.memory = runtime.memory;
    this.variant = runtime.variant;
    this.live = new Set();
    this.metrics = new Set();  // MotionMetrics objects, destroyed with the decoder
    this.spares = new SpareBuffers();  // buffers of released copies, for the next toArrays()
    this.handle = this.x.rs_decoder_create();
    this.scratch = this.x.rs_alloc(16);  // out slots: a pointer at +0, a length at +4, a double at +8
    if (!this.handle || !this.scratch) throw new RigDecodeError('OUT_OF_MEMORY', '', 'cannot create a decoder');
    this.configure(options);
    // What the C decoder holds now (its defaults), so that a decode with the same options sets nothing.
    this.settings = { mask: ALL_FIELDS, ids: '', idCount: 0, types: '', typeCount: 0, partial: false };
  }

  // Hands the decode options that differ from the C decoder's current ones to it.
  applySettings(settings) {
    const current = this.settings;
    if (settings.mask !== current.mask && this.x.rs_decoder_set_fields(this.handle, settings.mask) !== 0) {
      throw invalidArgument('decode option fields was refused');
    }
    if (settings.partial !== current.partial) this.x.rs_decoder_set_partial(this.handle, settings.partial ? 1 : 0);
    if (settings.ids !== current.ids || settings.idCount !== current.idCount) this.setRigNames(STRING_ID, settings.ids, settings.idCount);
    if (settings.types !== current.types || settings.typeCount !== current.typeCount) this.setRigNames(STRING_TYPE, settings.types, settings.typeCount);
    this.settings = settings;
  }

  // rs_decoder_set_rigs with `count` names joined by NUL (each NUL-terminated in WASM memory).
  setRigNames(which, joined, count) {
    let pointer = 0, size = 0;
    if (count > 0) [pointer, size] = this.copyInString(joined + '\0');
    try {
      const code = this.x.rs_decoder_set_rigs(this.handle, which, pointer, size);
      if (code !== 0) throw new RigDecodeError(this.codeName(code), '', 'decode option rigs was refused');
    } finally {
      if (pointer) this.x.rs_free(pointer);
    }
  }

  configure(options) {
    const limits = options.limits || {};
    for (const [name, value] of Object.entries(limits)) {
      if (!(name in LIMITS)) throw invalidArgument(`unknown limit ${name}`);
      if (this.x.rs_decoder_set_limit(this.handle, LIMITS[name], value) !== 0) {
        throw invalidArgument(`limits.${name} must be a non-negative integer in range, got ${value}`);
      }
    }
    if (options.strictVersion !== undefined) this.x.rs_decoder_set_strict_version(this.handle, options.strictVersion ? 1 : 0);
    this.maxInputBytes = this.x.rs_decoder_get_limit(this.handle, LIMITS.maxInputBytes);
  }

  u32(pointer) {
    return new Uint32Array(this.memory.buffer, pointer, 1)[0];
  }

  // A C string returned as pointer + length (length written to the scratch slot).
  string(pointer) {
    const length = this.u32(this.scratch + 4);
    return length === 0 ? '' : utf8Decoder.decode(new Uint8Array(this.memory.buffer, pointer >>> 0, length));
  }

  allocate(size) {
    const pointer = this.x.rs_alloc(size) >>> 0;
    if (pointer === 0) throw new RigDecodeError('OUT_OF_MEMORY', '', `cannot allocate ${size} bytes for the input`);
    return pointer;
  }

  tooLarge(size) {
    return new RigDecodeError('INPUT_TOO_LARGE', '',
      `input is ${size} bytes, more than the limit of ${this.maxInputBytes} bytes`);
  }

  // Copies bytes or a string into a new rs_alloc block (free it with rs_free); returns [pointer, size].
  copyIn(input) {
    if (typeof input === 'string') return this.copyInString(input);
    const bytes = asBytes(input);
    if (bytes.length > this.maxInputBytes) throw this.tooLarge(bytes.length);
    const pointer = this.allocate(bytes.length);
    new Uint8Array(this.memory.buffer, pointer, bytes.length).set(bytes);
    return [pointer, bytes.length];
  }

  copyInString(text) {
    // Each UTF-16 unit becomes at least 1 and at most 3 UTF-8 bytes.
    if (text.length > this.maxInputBytes) throw this.tooLarge(text.length);
    if (text.length > (1 << 22)) {
      return this.copyIn(utf8Encoder.encode(text));  // exact size instead of a 3x buffer
    }
    const capacity = text.length * 3;
    const pointer = this.allocate(capacity);
    const { written } = utf8Encoder.encodeInto(text, new Uint8Array(this.memory.buffer, pointer, capacity));
    return [pointer, written];
  }

  codeName(code) {
    return utf8Decoder.decode(this.cString(this.x.rs_error_code_name(code)));
  }

  // Writes the input once, into the decoder's own buffer, where the payloads are decoded from
  // (rs_decoder_input_buffer: reused from decode to decode); returns its size in bytes.
  // The view written through is made after the call that may grow memory, and dropped here.
  writeInput(input) {
    if (typeof input === 'string') return this.writeString(input);
    const bytes = asBytes(input);
    if (bytes.length > this.maxInputBytes) throw this.tooLarge(bytes.length);
    const pointer = this.inputBuffer(bytes.length);
    new Uint8Array(this.memory.buffer, pointer, bytes.length).set(bytes);
    return bytes.length;
  }

  writeString(text) {
    // Each UTF-16 unit becomes at least 1 and at most 3 UTF-8 bytes.
    if (text.length > this.maxInputBytes) throw this.tooLarge(text.length);
    if (text.length > (1 << 22)) return this.writeInput(utf8Encoder.encode(text));  // exact size instead of a 3x buffer
    const capacity = text.length * 3;
    const pointer = this.inputBuffer(capacity);
    return utf8Encoder.encodeInto(text, new Uint8Array(this.memory.buffer, pointer, capacity)).written;
  }

  inputBuffer(capacity) {
    const pointer = this.callModule(() => this.x.rs_decoder_input_buffer(this.handle, capacity)) >>> 0;
    if (pointer === 0) throw new RigDecodeError('OUT_OF_MEMORY', '', `cannot allocate ${capacity} bytes for the input`);
    return pointer;
  }

  lastError(code) {
    const name = this.codeName(code);
    const path = this.string(this.x.rs_last_error_path(this.handle, this.scratch + 4));
    const message = this.string(this.x.rs_last_error_message(this.handle, this.scratch + 4));
    return new RigDecodeError(name, path, message);
  }

  cString(pointer) {
    const heap = new Uint8Array(this.memory.buffer);
    let end = pointer >>> 0;
    while (heap[end] !== 0) end++;
    return heap.subarray(pointer >>> 0, end);
  }

  // After a trap (the engine's stack exhausted, or an abort on allocation failure) the module's
  // state cannot be trusted: its stack pointer is not restored. The decoder refuses further work.
  checkUsable() {
    if (this.trapped) {
      throw new RigDecodeError('OUT_OF_MEMORY', '', `the WebAssembly module trapped earlier (${this.trapped}); create a new decoder`);
    }
  }

  callModule(fn) {
    try {
      return fn();
    } catch (error) {
      if (error instanceof RigDecodeError) throw error;
      this.trapped = String(error && error.message ? error.message : error);
      throw new RigDecodeError('OUT_OF_MEMORY', '', `the WebAssembly module trapped (${this.trapped}); create a new decoder`);
    }
  }

  // Decodes `input` into a C segment; returns its pointer (free it with rs_segment_free).
  decodeToPointer(input, options) {
    this.checkUsable();
    this.applySettings(decodeSettings(options));
    const size = this.writeInput(input);
    const code = this.callModule(() => this.x.rs_decode_input(this.handle, size, this.scratch));
    if (code !== 0) throw this.lastError(code);
    return this.u32(this.scratch);
  }

  decode(input, options) {
    const segmentPointer = this.decodeToPointer(input, options);
    try {
      const segment = new Segment(INTERNAL, this, segmentPointer);
      this.live.add(segment);
      return segment;
    } catch (error) {
      this.x.rs_segment_free(segmentPointer);
      throw error;
    }
  }

  // decode() + toArrays() + free() in the packed form of the worker protocol (packed.js), for the
  // worker: the C segment's header, rig table and rig text are copied out as they are, with no
  // Segment or Rig object in between, and the arena is copied into a spare when one fits. No
  // view of the segment outlives this call, so its memory needs no detaching (memory.grow(0)).
  decodePacked(input, options) {
    const pointer = this.decodeToPointer(input, options);
    try {
      const x = this.x;
      const rigCount = x.rs_segment_rig_count(pointer) >>> 0;
      const { text, table } = rigText(this, pointer, rigCount);
      const errors = segmentErrors(this, pointer);
      const arena = this.copyArena(x.rs_segment_arena(pointer) >>> 0, x.rs_segment_arena_count(pointer) >>> 0, true);
      return packDecodedSegment({
        version: this.string(x.rs_segment_version(pointer, this.scratch + 4)),
        startFrame: x.rs_segment_start_frame(pointer), endFrame: x.rs_segment_end_frame(pointer), fps: x.rs_segment_fps(pointer),
        rigCount, rigTable: table || rigTableView(this, pointer, rigCount), rigText: text, buffer: arena.buffer, errors,
      });
    } finally {
      this.x.rs_segment_free(pointer);
    }
  }

  // A Float32Array copy of a segment's arena (`count` floats at `pointer`): into a released
  // buffer when `reuse` and one fits (spare-buffers.js), else into a new one. The view of WASM
  // memory is made here, after the caller's module calls.
  copyArena(pointer, count, reuse) {
    const source = new Float32Array(this.memory.buffer, pointer, count);
    const spare = reuse ? this.spares.take(source.byteLength) : null;
    return spare ? copyIntoSpare(spare, source) : source.slice();
  }

  // Runs rs_rig_pose into a scratch area of WASM memory and copies the result into `out`.
  pose(segmentPointer, index, frame, out) {
    if (!this.poseScratch) {
      this.poseScratch = this.x.rs_alloc(POSE_FLOATS * 4) >>> 0;
      if (!this.poseScratch) throw new RigDecodeError('OUT_OF_MEMORY', '', 'cannot allocate pose scratch');
    }
    this.checkUsable();
    const code = this.callModule(() => this.x.rs_rig_pose(segmentPointer, index, frame, this.poseScratch, this.poseScratch + POSITION_FLOATS * 4));
    if (code !== 0) return false;
    const floats = new Float32Array(this.memory.buffer, this.poseScratch, POSE_FLOATS);
    out.positions.set(floats.subarray(0, POSITION_FLOATS));
    out.rotations.set(floats.subarray(POSITION_FLOATS, POSE_FLOATS));
    return true;
  }

  // A C metrics object with `options` applied; its handle, or throws (nothing left allocated).
  createMetrics(options) {
    this.checkUsable();
    const handle = this.x.rs_metrics_create();
    if (!handle) throw new RigDecodeError('OUT_OF_MEMORY', '', 'cannot create a metrics object');
    try {
      for (const [name, value] of Object.entries(options)) {
        if (name === 'teams') this.setMetricsTeams(handle, value);
        else if (name === 'ballType') this.setMetricsStrings(handle, 'ballType', [value]);
        else if (name === 'heatmapBounds') this.setMetricsBounds(handle, value);
        else this.setMetricsOption(handle, name, value);
      }
    } catch (error) {
      this.x.rs_metrics_destroy(handle);
      throw error;
    }
    return handle;
  }

  setMetricsOption(handle, name, value) {
    if (!Object.hasOwn(METRICS_OPTIONS, name)) throw invalidArgument(`unknown metrics option ${name}`);
    if (typeof value !== 'number') throw invalidArgument(`metrics option ${name} must be a number, got ${typeof value}`);
    const code = this.x.rs_metrics_set_option(handle, METRICS_OPTIONS[name], value);
    if (code !== 0) throw this.metricsError(handle, code);
  }

  // teams: { rigId: team } (or [[rigId, team], ...]); "" puts a rig in no team.
  setMetricsTeams(handle, teams) {
    const entries = Array.isArray(teams) ? teams : teams !== null && typeof teams === 'object' ? Object.entries(teams) : null;
    if (!entries) throw invalidArgument('metrics option teams must be an object { rigId: team } or [[rigId, team], ...]');
    for (const entry of entries) {
      if (!Array.isArray(entry) || entry.length !== 2 || typeof entry[0] !== 'string' || typeof entry[1] !== 'string') {
        throw invalidArgument(`metrics option teams: every entry must be [rigId, team] strings, got ${JSON.stringify(entry)}`);
      }
      this.setMetricsStrings(handle, 'teams', entry);
    }
  }

  // One call of rs_metrics_set_team (two strings) or rs_metrics_set_ball_type (one).
  setMetricsStrings(handle, option, strings) {
    if (strings.some((text) => typeof text !== 'string')) throw invalidArgument(`metrics option ${option} must be a string`);
    const copies = [];
    try {
      for (const text of strings) copies.push(this.copyInString(text));
      const [[a, aLength], [b, bLength] = []] = copies;
      const code = option === 'teams' ? this.x.rs_metrics_set_team(handle, a, aLength, b, bLength) : this.x.rs_metrics_set_ball_type(handle, a, aLength);
      if (code !== 0) throw this.metricsError(handle, code);
    } finally {
      if (!this.trapped) for (const [pointer] of copies) this.x.rs_free(pointer);
    }
  }

  // heatmapBounds: [minX, minZ, maxX, maxZ] (a pitch), or null for the data's bounding box.
  setMetricsBounds(handle, bounds) {
    const fixed = bounds !== null;
    if (fixed && !(Array.isArray(bounds) && bounds.length === 4 && bounds.every((v) => typeof v === 'number'))) {
      throw invalidArgument('metrics option heatmapBounds must be [minX, minZ, maxX, maxZ] or null');
    }
    const [minX, minZ, maxX, maxZ] = fixed ? bounds : [0, 0, 0, 0];
    const code = this.x.rs_metrics_set_heatmap_bounds(handle, fixed ? 1 : 0, minX, minZ, maxX, maxZ);
    if (code !== 0) throw this.metricsError(handle, code);
  }

  metricsError(handle, code) {
    const name = this.codeName(code);
    const path = this.string(this.x.rs_metrics_last_error_path(handle, this.scratch + 4));
    const message = this.string(this.x.rs_metrics_last_error_message(handle, this.scratch + 4));
    return new RigDecodeError(name, path, message);
  }

  // rs_metrics_heatmap, copied out at once as seconds per cell (count / fps, the JSON's division).
  heatmap(handle, rigId) {
    this.checkUsable();
    const [pointer, size] = this.copyInString(rigId);
    try {
      const geometry = this.metricsGeometry ??= this.allocate(8 * 8);
      const counts = this.x.rs_metrics_heatmap(handle, pointer, size, geometry) >>> 0;
      if (!counts) return null;
      const [cell, minX, minZ, nx, nz, stride, outside, fps] = new Float64Array(this.memory.buffer, geometry, 8);
      const rows = new Uint32Array(this.memory.buffer, counts, (nz - 1) * stride + nx);
      const seconds = new Float64Array(nx * nz);
      for (let j = 0; j < nz; j++) for (let i = 0; i < nx; i++) seconds[j * nx + i] = rows[j * stride + i] / fps;
      return { rig: rigId, cell, min: [minX, minZ], nx, nz, outsideSeconds: outside / fps, seconds };
    } finally {
      if (!this.trapped) this.x.rs_free(pointer);
    }
  }

  // `count` rows of `columns` doubles written by rs_metrics_rig_figures / _team_figures into a
  // buffer kept for the next call, copied out.
  metricsTable(handle, count, columns, fetchRows) {
    const bytes = count * columns * 8;
    if (!bytes) return new Float64Array(0);
    if ((this.tableBytes ?? 0) < bytes) {
      if (this.tableBuffer) this.x.rs_free(this.tableBuffer);
      this.tableBuffer = 0;
      this.tableBytes = 0;
      this.tableBuffer = this.allocate(bytes);
      this.tableBytes = bytes;
    }
    fetchRows(handle, this.tableBuffer, count * columns);
    return new Float64Array(this.memory.buffer, this.tableBuffer, count * columns).slice();
  }

  // rs_metrics_speed_trace, copied out at once: the view lives only until the next add().
  speedTrace(handle, rigId) {
    this.checkUsable();
    const [pointer, size] = this.copyInString(rigId);
    try {
      const speeds = this.x.rs_metrics_speed_trace(handle, pointer, size, this.scratch + 8, this.scratch + 4) >>> 0;
      const count = new Uint32Array(this.memory.buffer, this.scratch + 4, 1)[0];
      if (!speeds || !count) return null;
      const firstFrame = new Float64Array(this.memory.buffer, this.scratch + 8, 1)[0];
      return { firstFrame, speeds: new Float64Array(this.memory.buffer, speeds, count).slice() };
    } finally {
      if (!this.trapped) this.x.rs_free(pointer);
    }
  }

  // The JSON text of rs_metrics_json; the heatmap rig's id is copied in (a few bytes).
  metricsJson(handle, heatmapRig) {
    this.checkUsable();
    let pointer = 0, size = 0;
    if (heatmapRig !== undefined) [pointer, size] = this.copyInString(heatmapRig);
    let text;
    try {
      text = this.callModule(() => this.x.rs_metrics_json(handle, pointer, size, this.scratch + 4)) >>> 0;
    } finally {
      if (pointer && !this.trapped) this.x.rs_free(pointer);
    }
    if (text === 0) throw this.metricsError(handle, this.x.rs_metrics_last_error_code(handle));
    return this.string(text);
  }

  release(segment, pointer) {
    this.live.delete(segment);
    if (!this.trapped) this.x.rs_segment_free(pointer);
    // Detach every view handed out so far: the freed bytes may hold another segment next.
    this.memory.grow(0);
  }
}

/**
 * One decoded rig. Metadata are plain properties; the float fields are getters returning views
 * of WASM memory (see the view lifetime rule at the top of this file).
 */
class Rig {
  #state;
  #ranges;   // byteOffset, count of each field, one after the other
  #views = [null, null, null, null];
  #core;
  #segmentPointer;

  // `table` is the segment's rig table (rs_segment_rig_table) with this rig's row at `row`.
  constructor(token, state, core, segmentPointer, index, table, row, strings) {
    if (token !== INTERNAL) throw new TypeError('rigstream: rigs come from decoder.decode()');
    this.#state = state;
    this.#core = core;
    this.#segmentPointer = segmentPointer;
    this.index = index;
    this.id = strings[STRING_ID];
    this.type = strings[STRING_TYPE];
    this.name = strings[STRING_NAME];
    this.startFrame = table[row + RIG_TABLE.startFrame];
    this.endFrame = table[row + RIG_TABLE.endFrame];
    this.frameCount = this.endFrame - this.startFrame + 1;
    this.numRot = table[row + RIG_TABLE.nums + NUM_ROT];
    this.numOff = table[row + RIG_TABLE.nums + NUM_OFF];
    this.numLen = table[row + RIG_TABLE.nums + NUM_LEN];
    /** The fields decoded (decode option `fields`), in arena order; the others read as empty arrays. */
    this.fields = DECODED_FIELD_LISTS[table[row + RIG_TABLE.decodedFields]];
    const ranges = new Array(2 * FIELD_NAMES.length);  // byte offset and count per field
    for (let field = 0; field < FIELD_NAMES.length; field++) {
      ranges[2 * field] = state.arena + 4 * table[row + RIG_TABLE.fieldOffsets + field];
      ranges[2 * field + 1] = table[row + RIG_TABLE.fieldCounts + field];
    }
    this.#ranges = ranges;
  }

  #view(field) {
    const state = this.#state;
    if (!state.alive) throw new SegmentFreedError(`rig ${JSON.stringify(this.id)} belongs to a freed segment`);
    const buffer = state.memory.buffer;
    const cached = this.#views[field];
    if (cached && cached.buffer === buffer) return cached;
    const byteOffset = this.#ranges[2 * field], count = this.#ranges[2 * field + 1];
    const view = new Float32Array(buffer, byteOffset, count);
    this.#views[field] = view;
    return view;
  }

  /** Root locations, xyz per frame. */
  get loc() { return this.#view(0); }
  /** Joint rotations, xyzw per joint per frame (as decoded: not normalised). */
  get boneRot() { return this.#view(1); }
  /** Bone offsets, xyz per offset per frame. */
  get boneOff() { return this.#view(2); }
  /** Bone lengths, one per length. */
  get boneLen() { return this.#view(3); }

  /**
   * True when `field` was decoded (decode option `fields`), even if the rig has no such values
   * (a ball's boneRot with numRot 0); false when it was left out, its array then empty.
   */
  has(field) {
    if (!FIELD_NAMES.includes(field)) throw invalidArgument(`unknown field ${JSON.stringify(field)} (fields are ${FIELD_NAMES.join(', ')})`);
    return this.fields.includes(field);
  }

  // Throws when the rig has values in a field that was not decoded: `what` needs them all.
  #requireFields(what) {
    const missing = FIELD_NAMES.filter((field) => !this.fields.includes(field) && FIELD_VALUES[field](this) > 0);
    if (missing.length) {
      throw invalidArgument(`rig ${JSON.stringify(this.id)} was decoded without ${missing.join(', ')} (decode option fields): ${what} needs them`);
    }
  }

  /** A copy that outlives the segment: the same properties, arrays in their own buffers. */
  copy() {
    return {
      id: this.id, type: this.type, name: this.name, startFrame: this.startFrame,
      endFrame: this.endFrame, frameCount: this.frameCount, numRot: this.numRot,
      numOff: this.numOff, numLen: this.numLen, fields: [...this.fields],
      loc: this.loc.slice(), boneRot: this.boneRot.slice(), boneOff: this.boneOff.slice(),
      boneLen: this.boneLen.slice(),
    };
  }

  /** The pose at an absolute, possibly fractional frame (see sampleRig). */
  sample(frame, out) {
    this.#requireFields('sample()');
    return sampleRig(this, frame, out);
  }

  /**
   * Forward kinematics of a humanoid (numRot 20) at an absolute, possibly fractional frame,
   * computed in WASM by the C++ pose maths (docs/skeleton.md): { frame, positions
   * (20 joints x xyz, seed order), rotations (20 world quaternions xyzw) }, own arrays; `out`
   * (a previous result) is reused. Throws RigDecodeError INVALID_ARGUMENT for other rigs or a NaN frame.
   */
  pose(frame, out) {
    if (!this.#state.alive) throw new SegmentFreedError(`rig ${JSON.stringify(this.id)} belongs to a freed segment`);
    if (typeof frame !== 'number') throw invalidArgument(`pose frame must be a number, got ${typeof frame}`);
    this.#requireFields('pose()');
    const result = out || { frame: 0, positions: new Float32Array(POSITION_FLOATS), rotations: new Float32Array(POSE_FLOATS - POSITION_FLOATS) };
    if (!this.#core.pose(this.#segmentPointer, this.index, frame, result)) {
      throw invalidArgument(`rig ${JSON.stringify(this.id)} cannot be posed at frame ${frame} (needs numRot 20, has ${this.numRot})`);
    }
    result.frame = Math.min(Math.max(frame, this.startFrame), this.endFrame);
    return result;
  }

  toJSON() {
    return this.copy();
  }
}

// The rig table of a segment (rs_segment_rig_table, RIG_TABLE columns): a view of WASM memory,
// valid until the next call into the module.
function rigTableView(core, pointer, count) {
  const table = core.x.rs_segment_rig_table(pointer) >>> 0;
  return new Float64Array(core.memory.buffer, table, count * RIG_TABLE.width);
}

// Every rig string of a segment (RIG_STRING_COUNT per rig) as one text from one call,
// rs_segment_rig_strings, cut by the UTF-16 lengths of the rig table. Should those not add up
// (never for the valid UTF-8 the ABI promises), each string is read on its own (rs_rig_string)
// and `table` is a copy of the rig table with those strings' lengths; otherwise it is null.
function rigText(core, pointer, count) {
  const x = core.x;
  if (count === 0) return { text: '', table: null };
  const text = core.string(x.rs_segment_rig_strings(pointer, core.scratch + 4));
  const lengths = rigTableView(core, pointer, count);
  let total = 0;
  for (let i = 0; i < count; i++) {
    for (let which = 0; which < RIG_STRING_COUNT; which++) total += lengths[i * RIG_TABLE.width + RIG_TABLE.stringLengths + which];
  }
  if (total === text.length) return { text, table: null };
  const table = lengths.slice();
  let joined = '';
  for (let i = 0; i < count; i++) {
    for (let which = 0; which < RIG_STRING_COUNT; which++) {
      const string = core.string(x.rs_rig_string(pointer, i, which, core.scratch + 4));
      table[i * RIG_TABLE.width + RIG_TABLE.stringLengths + which] = string.length;
      joined += string;
    }
  }
  return { text: joined, table };
}

// Every rig of a segment from two calls (rs_segment_rig_strings, rs_segment_rig_table) instead
// of some twenty per rig. The table's view is made after the last call and dropped here.
function makeRigs(core, state, pointer, count) {
  if (count === 0) return [];
  const { text, table: exactLengths } = rigText(core, pointer, count);
  const table = rigTableView(core, pointer, count);
  const lengths = exactLengths || table;
  const rigs = new Array(count);
  let at = 0;
  for (let i = 0; i < count; i++) {
    const strings = new Array(RIG_STRING_COUNT);
    for (let which = 0; which < RIG_STRING_COUNT; which++) {
      strings[which] = text.slice(at, (at += lengths[i * RIG_TABLE.width + RIG_TABLE.stringLengths + which]));
    }
    rigs[i] = new Rig(INTERNAL, state, core, pointer, i, table, i * RIG_TABLE.width, strings);
  }
  return rigs;
}

// The rig errors of a partial decode (rs_segment_error_*), as frozen plain objects.
function segmentErrors(core, pointer) {
  const x = core.x;
  const errors = [];
  const count = x.rs_segment_error_count(pointer) >>> 0;
  for (let i = 0; i < count; i++) {
    const code = core.codeName(x.rs_segment_error_code(pointer, i));
    const path = core.string(x.rs_segment_error_path(pointer, i, core.scratch + 4));
    const message = core.string(x.rs_segment_error_message(pointer, i, core.scratch + 4));
    const id = core.string(x.rs_segment_error_rig(pointer, i, core.scratch + 4));
    errors.push(Object.freeze({ id: id === '' ? null : id, code, path, message }));
  }
  return errors;
}

/** A decoded segment. Call free() when done (idempotent); its rigs' arrays die with it. */
class Segment {
  #state;
  #core;
  #pointer;

  constructor(token, core, pointer) {
    if (token !== INTERNAL) throw new TypeError('rigstream: segments come from decoder.decode()');
    const x = core.x;
    this.#core = core;
    this.#pointer = pointer;
    this.#state = {
      alive: true,
      memory: core.memory,
      arena: x.rs_segment_arena(pointer) >>> 0,
      arenaCount: x.rs_segment_arena_count(pointer) >>> 0,
    };
    this.version = core.string(x.rs_segment_version(pointer, core.scratch + 4));
    this.startFrame = x.rs_segment_start_frame(pointer);
    this.endFrame = x.rs_segment_end_frame(pointer);
    this.fps = x.rs_segment_fps(pointer);
    const count = x.rs_segment_rig_count(pointer) >>> 0;
    this.rigs = Object.freeze(makeRigs(core, this.#state, pointer, count));
    /** Rigs a partial decode left out, in rig order: { code, path, message }; always empty after a strict decode. */
    this.errors = Object.freeze(segmentErrors(core, pointer));
    SEGMENT_HANDLES.set(this, { core, pointer, state: this.#state });
  }

  /** True once free() has run. */
  get freed() { return !this.#state.alive; }

  /** Frame count of the header's range. */
  get frameCount() { return this.endFrame - this.startFrame + 1; }

  /** Releases the WASM memory; later access to rig arrays throws SegmentFreedError. Idempotent. */
  free() {
    if (!this.#state.alive) return;
    this.#state.alive = false;
    this.#core.release(this, this.#pointer);
  }

  /** The rig with this id, or undefined. */
  rig(id) {
    return this.rigs.find((rig) => rig.id === id);
  }

  /**
   * A copy that outlives the segment (plain objects, the shape of a Segment without methods).
   * All rigs' arrays are views of ONE ArrayBuffer (`arrays.buffer`), so it transfers cheaply: a
   * new one, or one handed back with decoder.release(), which may be longer than the views.
   */
  toArrays() {
    return this.#copy(true);
  }

  // toArrays(), into a released buffer when `reuse` and one fits.
  #copy(reuse) {
    const state = this.#state;
    if (!state.alive) throw new SegmentFreedError('toArrays() on a freed segment');
    const arena = this.#core.copyArena(state.arena, state.arenaCount, reuse);
    const rigs = this.rigs.map((rig) => {
      const part = (view) => arena.subarray((view.byteOffset - state.arena) / 4, (view.byteOffset - state.arena) / 4 + view.length);
      return {
        id: rig.id, type: rig.type, name: rig.name, startFrame: rig.startFrame, endFrame: rig.endFrame,
        frameCount: rig.frameCount, numRot: rig.numRot, numOff: rig.numOff, numLen: rig.numLen,
        fields: [...rig.fields], loc: part(rig.loc), boneRot: part(rig.boneRot), boneOff: part(rig.boneOff), boneLen: part(rig.boneLen),
      };
    });
    return {
      version: this.version, startFrame: this.startFrame, endFrame: this.endFrame, fps: this.fps,
      rigs, errors: this.errors.map((error) => ({ ...error })), buffer: arena.buffer,
    };
  }

  toJSON() {
    const arrays = this.#copy(false);  // a copy nobody can release: no spare for it
    delete arrays.buffer;
    return arrays;
  }
}

// `using segment = decoder.decode(bytes)` frees the segment at the end of the block.
if (typeof Symbol.dispose === 'symbol') {
  Segment.prototype[Symbol.dispose] = function dispose() { this.free(); };
}

/**
 * Motion metrics (rigstream::MotionMetrics, docs/metrics.md) in the decoder's WASM instance: add()
 * reads a segment's arena in place (no positions cross into JavaScript), snapshot() returns the
 * figures as the object `rigstream metrics` prints. From decoder.createMetrics().
 */
class MotionMetrics {
  #core;
  #handle;
  #rigNames = [];   // [id, type, team] per rig index: rigs only ever append until reset()
  #teamNames = [];

  constructor(token, core, handle) {
    if (token !== INTERNAL) throw new TypeError('rigstream: use decoder.createMetrics()');
    this.#core = core;
    this.#handle = handle;
  }

  #live() {
    if (!this.#handle) throw new SegmentFreedError('the metrics object was destroyed');
    return this.#core;
  }

  /** True once destroy() has run (or the decoder was destroyed). */
  get destroyed() { return !this.#handle; }

  /**
   * Feeds a segment of the same decoder, in frame order. Throws RigDecodeError (BAD_FRAME_RANGE
   * for a segment with no frame after those fed, INVALID_ARGUMENT for another fps or a segment
   * of another decoder) and SegmentFreedError for a freed segment; an error changes nothing.
   */
  add(segment) {
    const core = this.#live();
    const info = SEGMENT_HANDLES.get(segment);
    if (!info) throw invalidArgument('metrics.add() takes a Segment from decoder.decode()');
    if (info.core !== core) throw invalidArgument('metrics.add(): the segment belongs to another decoder (each decoder has its own WASM memory)');
    if (!info.state.alive) throw new SegmentFreedError('metrics.add() of a freed segment');
    core.checkUsable();
    const code = core.callModule(() => core.x.rs_metrics_add(this.#handle, info.pointer));
    if (code !== 0) throw core.metricsError(this.#handle, code);
  }

  /** The figures as JSON text, byte for byte what `rigstream metrics` prints for the same segments. */
  json(options = {}) {
    const core = this.#live();
    const heatmap = options.heatmap;
    if (heatmap !== undefined && typeof heatmap !== 'string') throw invalidArgument(`heatmap must be a rig id (string), got ${typeof heatmap}`);
    return core.metricsJson(this.#handle, heatmap);
  }

  /** The figures as an object (JSON.parse of json()); { heatmap: rigId } adds that rig's heatmap. */
  snapshot(options) {
    return JSON.parse(this.json(options));
  }

  /**
   * The figures as numbers without JSON (for a table refreshed after every segment: about 20
   * times cheaper than snapshot()): { frames, rigs: [{ id, team, type, ...RIG_FIGURES }], teams:
   * [{ id, ...TEAM_FIGURES }] } with the same doubles snapshot() gives (bands by name, `team`
   * null for none, `nearestRig` an index into rigs or -1).
   */
  figures() {
    const core = this.#live();
    core.checkUsable();
    const rows = (count, columns, fetchRows, nameOf, cache, makeRow) => {
      const table = core.metricsTable(this.#handle, count, columns, fetchRows);
      const out = new Array(count);
      for (let i = 0; i < count; i++) out[i] = makeRow(table, i * columns, cache[i] ??= nameOf(i));
      return out;
    };
    const x = core.x, h = this.#handle;
    const name = (i, which) => core.string(x.rs_metrics_name(h, i, which, core.scratch + 4));
    const rigs = rows(x.rs_metrics_rig_figures(h, 0, 0), RIG_FIGURES.length, x.rs_metrics_rig_figures, (i) => {
      const team = name(i, 2);
      return { id: name(i, 0), team: team === '' ? null : team, type: name(i, 1) };
    }, this.#rigNames, RIG_FIGURE_ROW);
    const teams = rows(x.rs_metrics_team_figures(h, 0, 0), TEAM_FIGURES.length, x.rs_metrics_team_figures,
      (i) => ({ id: name(i, 3) }), this.#teamNames, TEAM_FIGURE_ROW);
    return { rigs, teams };
  }

  /**
   * The smoothed speed of `rigId` at each of its frames in the last add(): { firstFrame, speeds }
   * (a Float64Array copy, NaN where the rig had no accepted sample), or null when the rig was not
   * in that segment. A chart of speed per frame, from the same formula as every other figure.
   */
  speedTrace(rigId) {
    const core = this.#live();
    if (typeof rigId !== 'string') throw invalidArgument(`speedTrace() takes a rig id (string), got ${typeof rigId}`);
    return core.speedTrace(this.#handle, rigId);
  }

  /**
   * A rig's heatmap without the JSON report: { rig, cell, min: [x, z], nx, nz, outsideSeconds,
   * seconds: Float64Array(nx * nz) } (row j of the z cells at seconds[j * nx]), the numbers of
   * snapshot({ heatmap: rigId }).heatmap; null for a rig not seen or an empty heatmap.
   */
  heatmap(rigId) {
    const core = this.#live();
    if (typeof rigId !== 'string') throw invalidArgument(`heatmap() takes a rig id (string), got ${typeof rigId}`);
    return core.heatmap(this.#handle, rigId);
  }

  /** Forgets every frame and rig (options stay). */
  reset() {
    const core = this.#live();
    this.#rigNames = [];
    this.#teamNames = [];
    if (!core.trapped) core.x.rs_metrics_reset(this.#handle);
  }

  /** Frees the C++ object; later calls throw SegmentFreedError. Idempotent. */
  destroy() {
    const handle = this.#handle;
    if (!handle) return;
    this.#handle = 0;
    this.#core.metrics.delete(this);
    if (!this.#core.trapped) this.#core.x.rs_metrics_destroy(handle);
  }
}

if (typeof Symbol.dispose === 'symbol') {
  MotionMetrics.prototype[Symbol.dispose] = function dispose() { this.destroy(); };
}

/** A decoder bound to its own WebAssembly instance. Obtain one with `await createDecoder()`. */
class Decoder {
  #core;

  constructor(token, core) {
    if (token !== INTERNAL) throw new TypeError('rigstream: use `await createDecoder()`');
    this.#core = core;
    DECODER_CORES.set(this, core);
  }

  #live() {
    if (!this.#core) throw new SegmentFreedError('the decoder was destroyed');
    return this.#core;
  }

  /** 'simd' or 'scalar': the module variant this decoder runs. */
  get variant() { return this.#live().variant; }

  /** Segments decoded and not yet freed. */
  get liveSegments() { return this.#live().live.size; }

  /** Buffers handed back with release() and kept for the next toArrays() (at most 4). */
  get spareBuffers() { return this.#live().spares.count; }

  /** Bytes the C heap has allocated (malloc'ed and not freed): flat across decode/free cycles. */
  heapUsed() { return this.#live().x.rs_heap_used(); }

  /** Size of the WASM memory in bytes (grows, never shrinks). */
  get memoryBytes() { return this.#live().memory.buffer.byteLength; }

  /** The current limits (same names as the `limits` option). */
  get limits() {
    const core = this.#live();
    const out = {};
    for (const [name, index] of Object.entries(LIMITS)) out[name] = core.x.rs_decoder_get_limit(core.handle, index);
    return out;
  }

  /**
   * Decodes one segment (Uint8Array, any ArrayBuffer view, ArrayBuffer or string). Throws
   * RigDecodeError (code, path) for bad input; the decoder stays usable. `options`: `fields`
   * (names of FIELD_NAMES to decode; default all), `rigs` (ids, or { ids, types }; default all),
   * `partial` (keep the rigs that decode, list the others in segment.errors).
   */
  decode(input, options) {
    return this.#live().decode(input, options);
  }

  /**
   * Hands the buffer of a SegmentArrays (from toArrays(), or its ArrayBuffer) back, so that a
   * later toArrays() writes into it instead of new memory. Every view of the copy is detached
   * (length 0) at once; an empty or already detached buffer is ignored, and after destroy()
   * nothing is taken (the copy stays usable). At most SPARE_BUFFER_LIMIT (4) are kept.
   */
  release(arrays) {
    const buffer = releasedBuffer(arrays, 'decoder.release()');
    if (buffer && this.#core) this.#core.spares.put(detachBuffer(buffer, 'decoder.release()'));
  }

  /** Decodes each input, calls fn(segment, index), frees the segment when fn returns or throws. */
  decodeEach(inputs, fn, options) {
    const results = [];
    let index = 0;
    for (const input of inputs) {
      const segment = this.decode(input, options);
      try {
        results.push(fn(segment, index++));
      } finally {
        segment.free();
      }
    }
    return results;
  }

  /** Decodes every input into copies (segment.toArrays()); nothing stays in WASM memory. */
  decodeMany(inputs, options) {
    return this.decodeEach(inputs, (segment) => segment.toArrays(), options);
  }

  /**
   * Streams segments from an (async) iterable of inputs. Each yielded segment is freed when the
   * consumer asks for the next one or leaves the loop, so keep copies of what must outlive it.
   */
  async *stream(inputs, options) {
    for await (const input of inputs) {
      const segment = this.decode(input, options);
      try {
        yield segment;
      } finally {
        segment.free();
      }
    }
  }

  /**
   * Motion metrics computed in this decoder's WASM instance from its segments (options: the
   * names of METRICS_OPTIONS, numbers; `teams` { rigId: team }, `ballType`, `heatmapBounds`
   * [minX, minZ, maxX, maxZ]; checked as a whole by the first add()).
   */
  createMetrics(options = {}) {
    const core = this.#live();
    if (options === null || typeof options !== 'object') throw invalidArgument('createMetrics() options must be an object');
    const metrics = new MotionMetrics(INTERNAL, core, core.createMetrics(options));
    core.metrics.add(metrics);
    return metrics;
  }

  /** Frees every live segment and metrics object and the decoder; later calls throw SegmentFreedError. Idempotent. */
  destroy() {
    const core = this.#core;
    if (!core) return;
    for (const segment of [...core.live]) segment.free();
    for (const metrics of [...core.metrics]) metrics.destroy();
    if (!core.trapped) {
      core.x.rs_decoder_destroy(core.handle);
      core.x.rs_free(core.scratch);
      if (core.poseScratch) core.x.rs_free(core.poseScratch);
      if (core.tableBuffer) core.x.rs_free(core.tableBuffer);
      if (core.metricsGeometry) core.x.rs_free(core.metricsGeometry);
    }
    core.spares.clear();
    DECODER_CORES.delete(this);
    this.#core = null;
  }
}

if (typeof Symbol.dispose === 'symbol') {
  Decoder.prototype[Symbol.dispose] = function dispose() { this.destroy(); };
}

/**
 * decoder.decode(input, options).toArrays() then free(), in the packed form of the worker
 * protocol (packed.js): the worker's reply, made without Segment or Rig objects. Throws as
 * decode() does.
 */
export function decodePacked(decoder, input, options) {
  const core = DECODER_CORES.get(decoder);
  if (!core) throw new SegmentFreedError('decodePacked() needs a live decoder of this module (it was destroyed, or comes from another copy of rigstream)');
  return core.decodePacked(input, options);
}

/**
 * A Decoder over a compiled module (instantiated here, on this thread). The entry points' own
 * createDecoder() find the module and call this; worker.js calls it with the module it is sent.
 */
export async function createDecoderFromModule(wasmModule, variant, options = {}) {
  const runtime = await instantiate(wasmModule);
  return new Decoder(INTERNAL, new Core({ ...runtime, variant }, options));
}
