// Benchmark (not a test): what the worker's decode reply costs to clone, as postMessage does
// (serialise in the worker, deserialise on the main thread), measured with structuredClone() on
// one thread: the SegmentArrays object graph of a real segment against its packed form
// (wasm/packed.js: the one buffer, a Float64Array of numbers, an array of strings), the buffer
// transferred in both (the difference of the two is what packing saves; the rest is the transfer
// of a buffer just written); and the unpacking that turns the packed form back into SegmentArrays.
//
// Usage: node bench/pool-reply-clone.mjs SEGMENT.json [--rounds N]   (e.g. a file of `rigstream simulate`)
import { readFileSync } from 'node:fs';
import { performance } from 'node:perf_hooks';
import { createDecoder } from 'rigstream';
import { packSegmentArrays, unpackSegmentArrays } from '../dist/packed.js';

const args = process.argv.slice(2);
const file = args.find((arg) => !arg.startsWith('--'));
const rounds = Number(args.includes('--rounds') ? args[args.indexOf('--rounds') + 1] : 5);
if (!file || !(rounds >= 1)) {
  console.error('usage: node bench/pool-reply-clone.mjs SEGMENT.json [--rounds N]');
  process.exit(2);
}
const decoder = await createDecoder();
const segment = decoder.decode(readFileSync(file));
const template = segment.toArrays();
segment.free();
// A fresh copy of the decoded segment, as a worker makes for each reply.
const copy = () => decoder.decodeMany([readFileSync(file)])[0];

// Microseconds per fn(input), each input made just before its call outside the timed part.
function time(make, fn, count = 500) {
  let total = 0;
  for (let i = 0; i < count; i++) {
    const input = make();
    const t0 = performance.now();
    fn(input);
    total += performance.now() - t0;
  }
  return (total / count) * 1000;
}

const packedOnce = packSegmentArrays(copy());
const rows = {
  'structuredClone(SegmentArrays), buffer transferred': () => time(copy, (arrays) => structuredClone(arrays, { transfer: [arrays.buffer] })),
  'structuredClone(packSegmentArrays(arrays)), buffer transferred': () => time(copy, (arrays) => {
    const packed = packSegmentArrays(arrays);
    structuredClone(packed, { transfer: [packed.buffer] });
  }),
  // The same packed reply each time: only the objects and views are made, no buffer.
  'unpackSegmentArrays(packed)': () => time(() => packedOnce, unpackSegmentArrays, 5000),
};
console.log(`${file}: ${template.rigs.length} rigs, ${template.buffer.byteLength} bytes of floats; median of ${rounds} rounds`);
console.log('\n| step | µs per reply |\n|---|---:|');
for (const [label, run] of Object.entries(rows)) {
  const times = Array.from({ length: rounds }, run).sort((a, b) => a - b);
  console.log(`| ${label} | ${times[Math.floor(rounds / 2)].toFixed(1)} |`);
}
decoder.destroy();
