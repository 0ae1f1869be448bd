// The decode reply of the worker protocol (worker-serve.js packs, pool.js unpacks): a
// SegmentArrays sent as its one buffer plus one table of numbers and one list of strings,
// because the structured clone of the object graph itself (a rig object per rig, key by key, and
// four views each, every one re-created on the other side) costs more than packing, cloning
// this and unpacking together (bench/README-wasm.md, "Worker pool: a whole match"). Only these
// two functions know the layout.
import { FIELD_NAMES } from './constants.js';

const HEADER_NUMBERS = 3;                            // startFrame, endFrame, fps
// startFrame, endFrame, numRot, numOff, numLen, the decoded fields as a bit mask, then
// (offset, length) in floats of each field's view of the buffer, in FIELD_NAMES order.
const RIG_NUMBERS = 6 + 2 * FIELD_NAMES.length;
const RIG_STRINGS = 3;                               // id, type, name

/** { buffer, numbers, strings, errors } of a SegmentArrays whose views all share one buffer. */
export function packSegmentArrays(arrays) {
  const { rigs } = arrays;
  const numbers = new Float64Array(HEADER_NUMBERS + rigs.length * RIG_NUMBERS);
  const strings = [arrays.version];
  numbers[0] = arrays.startFrame;
  numbers[1] = arrays.endFrame;
  numbers[2] = arrays.fps;
  let at = HEADER_NUMBERS;
  for (const rig of rigs) {
    let mask = 0;
    for (const field of rig.fields) mask |= 1 << FIELD_NAMES.indexOf(field);
    numbers[at++] = rig.startFrame;
    numbers[at++] = rig.endFrame;
    numbers[at++] = rig.numRot;
    numbers[at++] = rig.numOff;
    numbers[at++] = rig.numLen;
    numbers[at++] = mask;
    for (const field of FIELD_NAMES) {
      numbers[at++] = rig[field].byteOffset / 4;
      numbers[at++] = rig[field].length;
    }
    strings.push(rig.id, rig.type, rig.name);
  }
  return { buffer: arrays.buffer, numbers, strings, errors: arrays.errors };
}

function malformed(detail) {
  return new TypeError(`rigstream: the worker's decode reply is malformed (${detail}); is workerUrl a bundle of this version's 'rigstream/worker'?`);
}

/** The SegmentArrays of packSegmentArrays(arrays) (as segment.toArrays() makes it); throws a TypeError for anything else. */
export function unpackSegmentArrays(packed) {
  const { buffer, numbers, strings, errors } = packed || {};
  if (!(buffer instanceof ArrayBuffer) || !(numbers instanceof Float64Array) || !Array.isArray(strings) || !Array.isArray(errors)) {
    throw malformed('it needs buffer, numbers, strings and errors');
  }
  const rigCount = (numbers.length - HEADER_NUMBERS) / RIG_NUMBERS;
  if (!Number.isInteger(rigCount) || rigCount < 0 || strings.length !== 1 + rigCount * RIG_STRINGS ||
      !strings.every((text) => typeof text === 'string')) {
    throw malformed(`${numbers.length} numbers and ${strings.length} strings do not describe whole rigs`);
  }
  const floats = buffer.byteLength / 4;
  const view = (offset, length) => {
    if (!(Number.isInteger(offset) && Number.isInteger(length) && offset >= 0 && length >= 0 && offset + length <= floats)) {
      throw malformed(`a view [${offset}, +${length}) outside the ${floats} floats of the buffer`);
    }
    return new Float32Array(buffer, offset * 4, length);
  };
  const rigs = new Array(rigCount);
  for (let r = 0, at = HEADER_NUMBERS; r < rigCount; r++, at += RIG_NUMBERS) {
    const startFrame = numbers[at], endFrame = numbers[at + 1], mask = numbers[at + 5];
    const rig = {
      id: strings[1 + r * RIG_STRINGS], type: strings[2 + r * RIG_STRINGS], name: strings[3 + r * RIG_STRINGS],
      startFrame, endFrame, frameCount: endFrame - startFrame + 1,
      numRot: numbers[at + 2], numOff: numbers[at + 3], numLen: numbers[at + 4],
      fields: FIELD_NAMES.filter((_, field) => mask & (1 << field)),
    };
    FIELD_NAMES.forEach((field, k) => { rig[field] = view(numbers[at + 6 + 2 * k], numbers[at + 7 + 2 * k]); });
    rigs[r] = rig;
  }
  return { version: strings[0], startFrame: numbers[0], endFrame: numbers[1], fps: numbers[2], rigs, errors, buffer };
}
