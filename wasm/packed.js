// The decode reply of the worker protocol (worker-serve.js packs, pool.js unpacks): a
// SegmentArrays sent as its one buffer, one table of numbers and two strings, because the
// structured clone of the object graph itself (a rig object per rig, key by key, and four views
// each, every one re-created on the other side) costs more than packing, cloning this and
// unpacking together (bench/README-wasm.md, "Worker pool: a whole match").
//
// The table is the segment header (HEADER_NUMBERS) followed by one row per rig laid out as the
// C ABI's rig table (rs_segment_rig_table, columns RIG_TABLE): a worker copies that table out of
// WASM memory as it is, without making a JavaScript object per rig. The rigs' strings travel as
// one text, cut by the table's string-length columns (UTF-16 units), as rs_segment_rig_strings
// returns it. Only this file knows the reply's layout; the row's columns are the C ABI's
// (RIG_TABLE, generated from it).
//
// A reply comes from another thread, which may run any script (workerUrl): unpacking checks every
// number it uses and throws a TypeError for a reply that does not describe a decoded segment.
import { FIELD_NAMES, RIG_NUMS, RIG_STRINGS, RIG_TABLE } from './constants.js';
import { FIELD_VALUES } from './field-values.js';

/** Numbers before the first rig row: startFrame, endFrame, fps. */
export const HEADER_NUMBERS = 3;
const RIG_STRING_NAMES = Object.keys(RIG_STRINGS).sort((a, b) => RIG_STRINGS[a] - RIG_STRINGS[b]);
const RIG_NUM_NAMES = Object.keys(RIG_NUMS).sort((a, b) => RIG_NUMS[a] - RIG_NUMS[b]);

/**
 * The packed reply of a decoded segment straight from the C ABI's tables: `rigTable` (a view of
 * rs_segment_rig_table, `rigCount` rows, copied here), `rigText` (rs_segment_rig_strings),
 * `buffer` (the arena's copy, field offsets counted from its start) and `errors`.
 */
export function packDecodedSegment({ version, startFrame, endFrame, fps, rigCount, rigTable, rigText, buffer, errors }) {
  const numbers = new Float64Array(HEADER_NUMBERS + rigCount * RIG_TABLE.width);
  numbers[0] = startFrame;
  numbers[1] = endFrame;
  numbers[2] = fps;
  numbers.set(rigTable.subarray(0, rigCount * RIG_TABLE.width), HEADER_NUMBERS);
  return { buffer, numbers, strings: [version, rigText], errors };
}

/** The packed reply of a SegmentArrays whose views all share one buffer (the same layout). */
export function packSegmentArrays(arrays) {
  const { rigs } = arrays;
  const numbers = new Float64Array(HEADER_NUMBERS + rigs.length * RIG_TABLE.width);
  numbers[0] = arrays.startFrame;
  numbers[1] = arrays.endFrame;
  numbers[2] = arrays.fps;
  let text = '';
  rigs.forEach((rig, r) => {
    const row = HEADER_NUMBERS + r * RIG_TABLE.width;
    let mask = 0;
    for (const field of rig.fields) mask |= 1 << FIELD_NAMES.indexOf(field);
    numbers[row + RIG_TABLE.startFrame] = rig.startFrame;
    numbers[row + RIG_TABLE.endFrame] = rig.endFrame;
    RIG_NUM_NAMES.forEach((name, k) => { numbers[row + RIG_TABLE.nums + k] = rig[name]; });
    numbers[row + RIG_TABLE.decodedFields] = mask;
    FIELD_NAMES.forEach((field, f) => {
      numbers[row + RIG_TABLE.fieldOffsets + f] = rig[field].length ? rig[field].byteOffset / 4 : 0;
      numbers[row + RIG_TABLE.fieldCounts + f] = rig[field].length;
    });
    RIG_STRING_NAMES.forEach((name, k) => {
      numbers[row + RIG_TABLE.stringLengths + k] = rig[name].length;
      text += rig[name];
    });
  });
  return { buffer: arrays.buffer, numbers, strings: [arrays.version, text], errors: arrays.errors };
}

function malformed(detail) {
  return new TypeError(`rigstream: the worker's decode reply is malformed (${detail}); is workerUrl a bundle of this version's 'rigstream/worker'?`);
}

const isCount = (n) => Number.isSafeInteger(n) && n >= 0;
const isFrameRange = (start, end) => Number.isSafeInteger(start) && Number.isSafeInteger(end) && end >= start;
const isString = (text) => typeof text === 'string';

// A partial decode's rig error as segment.errors holds it: { id (string or null), code, path, message }.
function checkErrors(errors) {
  if (!Array.isArray(errors)) throw malformed('it needs buffer, numbers, strings and errors');
  errors.forEach((error, k) => {
    if (!error || typeof error !== 'object' || !(error.id === null || typeof error.id === 'string') ||
        !isString(error.code) || !isString(error.path) || !isString(error.message)) {
      throw malformed(`errors[${k}] is not { id, code, path, message }`);
    }
  });
}

// The counts and decoded fields of one rig, read into `rig`; throws for a row no decode makes.
function readRigCounts(numbers, row, r, rig) {
  const startFrame = numbers[row + RIG_TABLE.startFrame], endFrame = numbers[row + RIG_TABLE.endFrame];
  if (!isFrameRange(startFrame, endFrame)) throw malformed(`rig ${r}'s frames ${startFrame}..${endFrame} are not a range`);
  rig.startFrame = startFrame;
  rig.endFrame = endFrame;
  rig.frameCount = endFrame - startFrame + 1;
  for (let k = 0; k < RIG_NUM_NAMES.length; k++) {
    const count = numbers[row + RIG_TABLE.nums + k];
    if (!isCount(count)) throw malformed(`rig ${r}'s ${RIG_NUM_NAMES[k]} is ${count}`);
    rig[RIG_NUM_NAMES[k]] = count;
  }
  const mask = numbers[row + RIG_TABLE.decodedFields];
  if (!(Number.isInteger(mask) && mask >= 0 && mask < (1 << FIELD_NAMES.length))) throw malformed(`rig ${r}'s field mask is ${mask}`);
  rig.fields = FIELD_NAMES.filter((_, field) => mask & (1 << field));
  return mask;
}

/** The SegmentArrays of a packed reply (as segment.toArrays() makes it); throws a TypeError for anything else. */
export function unpackSegmentArrays(packed) {
  const { buffer, numbers, strings, errors } = packed || {};
  if (!(buffer instanceof ArrayBuffer) || !(numbers instanceof Float64Array) || !Array.isArray(strings)) {
    throw malformed('it needs buffer, numbers, strings and errors');
  }
  checkErrors(errors);
  const rigCount = (numbers.length - HEADER_NUMBERS) / RIG_TABLE.width;
  if (!Number.isInteger(rigCount) || rigCount < 0 || strings.length !== 2 || !strings.every((text) => typeof text === 'string')) {
    throw malformed(`${numbers.length} numbers and ${strings.length} strings do not describe whole rigs`);
  }
  if (!isFrameRange(numbers[0], numbers[1]) || !(Number.isFinite(numbers[2]) && numbers[2] > 0)) {
    throw malformed(`the header (frames ${numbers[0]}..${numbers[1]}, fps ${numbers[2]}) is not a segment's`);
  }
  const floats = buffer.byteLength / 4;
  const view = (offset, length) => {
    if (!(Number.isInteger(offset) && Number.isInteger(length) && offset >= 0 && length >= 0 && offset + length <= floats)) {
      throw malformed(`a view [${offset}, +${length}) outside the ${floats} floats of the buffer`);
    }
    return new Float32Array(buffer, offset * 4, length);
  };
  const text = strings[1];
  let at = 0;
  const rigs = new Array(rigCount);
  for (let r = 0; r < rigCount; r++) {
    const row = HEADER_NUMBERS + r * RIG_TABLE.width;
    const rig = {};
    for (let k = 0; k < RIG_STRING_NAMES.length; k++) {
      const length = numbers[row + RIG_TABLE.stringLengths + k];
      if (!(Number.isInteger(length) && length >= 0 && at + length <= text.length)) throw malformed(`rig ${r}'s strings run past the text`);
      rig[RIG_STRING_NAMES[k]] = text.slice(at, (at += length));
    }
    const mask = readRigCounts(numbers, row, r, rig);
    for (let f = 0; f < FIELD_NAMES.length; f++) {
      const field = FIELD_NAMES[f], count = numbers[row + RIG_TABLE.fieldCounts + f];
      const expected = mask & (1 << f) ? FIELD_VALUES[field](rig) : 0;  // a field left out holds nothing
      if (count !== expected) throw malformed(`rig ${r}'s ${field} has ${count} values, not ${expected}`);
      rig[field] = view(numbers[row + RIG_TABLE.fieldOffsets + f], count);
    }
    rigs[r] = rig;
  }
  if (at !== text.length) throw malformed(`${text.length - at} characters of rig text left over`);
  return { version: strings[0], startFrame: numbers[0], endFrame: numbers[1], fps: numbers[2], rigs, errors, buffer };
}
