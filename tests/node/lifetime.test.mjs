// View lifetime, memory growth and leaks: views never show wrong data, freed segments throw,
// memory growth re-derives views, and 10,000 decode/free cycles leave the heap flat.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { createDecoder, SegmentFreedError, RigDecodeError } from 'rigstream';
import { tempDir, ballSegment, zfpCompress, firstBitDifference } from './helpers.mjs';

let tmp;
before(() => { tmp = tempDir(); });
after(() => tmp.cleanup());

// A segment of `rigs` humanoids x `frames` frames whose decoded arena exceeds the initial 16 MiB
// memory many times over. Highly compressible (reversible mode on constant data) so the JSON stays small.
function hugeSegment(rigs, frames) {
  const rot = zfpCompress(tmp.dir, new Array(frames * 80).fill(0.5), [80, frames], { reversible: true });
  const loc = zfpCompress(tmp.dir, new Array(frames * 3).fill(1.25), [3, frames], { reversible: true });
  const b64 = (s) => Buffer.from(s.stream).toString('base64');
  const rig = (i) => ({ id: `h${i}`, type: 'humanoid', name: '', loc: b64(loc), boneRot: b64(rot), numRot: 20 });
  return {
    json: JSON.stringify({ version: '0.3.0', header: { startFrame: 0, endFrame: frames - 1, fps: 30 },
      rigs: Array.from({ length: rigs }, (_, i) => rig(i)) }),
    rotValue: rot.decoded[0],
  };
}

test('memory growth: a held view detaches (never wrong), the getter re-derives the same data', async () => {
  const decoder = await createDecoder();
  const small = ballSegment(tmp.dir, 30);
  const segment = decoder.decode(small.json);
  const held = segment.rigs[0].loc;
  assert.equal(firstBitDifference(held, small.decoded), -1);
  const before = decoder.memoryBytes;
  const big = hugeSegment(10, 6000);  // 10 x 6000 x 83 floats = 19.9 MB of floats
  const huge = decoder.decode(big.json);
  assert.ok(decoder.memoryBytes > before, `memory grew (${before} -> ${decoder.memoryBytes})`);
  assert.equal(held.length, 0, 'the old view is detached, not silently pointing at old memory');
  assert.equal(held[0], undefined);
  const fresh = segment.rigs[0].loc;
  assert.equal(fresh.buffer.byteLength, decoder.memoryBytes, 'the getter views the current memory');
  assert.equal(firstBitDifference(fresh, small.decoded), -1);
  assert.equal(huge.rigs[9].boneRot.length, 6000 * 80);
  assert.equal(huge.rigs[9].boneRot[6000 * 80 - 1], big.rotValue);
  huge.free();
  segment.free();
  decoder.destroy();
});

test('free(): getters throw SegmentFreedError, held views detach, free is idempotent', async () => {
  const decoder = await createDecoder();
  const a = ballSegment(tmp.dir, 30);
  const segment = decoder.decode(a.json);
  const rig = segment.rigs[0];
  const held = rig.loc;
  const copy = rig.copy();
  const arrays = segment.toArrays();
  segment.free();
  segment.free();
  assert.equal(segment.freed, true);
  assert.equal(held.length, 0, 'a view held across free() is detached');
  for (const field of ['loc', 'boneRot', 'boneOff', 'boneLen']) {
    assert.throws(() => rig[field], SegmentFreedError);
  }
  assert.throws(() => segment.toArrays(), (e) => e instanceof SegmentFreedError && e.code === 'SEGMENT_FREED');
  assert.throws(() => rig.sample(3), SegmentFreedError);
  // Copies outlive the segment, also after the memory is reused by another decode.
  const other = decoder.decode(ballSegment(tmp.dir, 30, { id: 'other' }).json);
  assert.equal(firstBitDifference(copy.loc, a.decoded), -1);
  assert.equal(firstBitDifference(arrays.rigs[0].loc, a.decoded), -1);
  assert.equal(arrays.rigs[0].loc.buffer, arrays.buffer, 'toArrays() shares one buffer');
  other.free();
  assert.equal(decoder.liveSegments, 0);
  decoder.destroy();
});

test('a live segment survives another segment being freed', async () => {
  const decoder = await createDecoder();
  const a = ballSegment(tmp.dir, 20);
  const keep = decoder.decode(a.json);
  const drop = decoder.decode(a.json);
  drop.free();
  assert.equal(firstBitDifference(keep.rigs[0].loc, a.decoded), -1);
  keep.free();
  decoder.destroy();
});

test('10,000 decode/free cycles: the WASM heap and memory stay flat', async () => {
  const decoder = await createDecoder();
  const input = new TextEncoder().encode(ballSegment(tmp.dir, 30).json);
  const broken = input.slice(0, input.length - 10);
  for (let i = 0; i < 100; i++) {  // warm-up with both inputs: allocator pools and buffers settle
    assert.throws(() => decoder.decode(broken), RigDecodeError);
    decoder.decode(input).free();  // last: a success leaves no error message behind
  }
  const heap = decoder.heapUsed();
  const memory = decoder.memoryBytes;
  for (let i = 0; i < 10000; i++) {
    const segment = decoder.decode(input);
    if (segment.rigs[0].loc.length !== 90) throw new Error(`cycle ${i}: wrong length`);
    segment.free();
    if (i % 10 === 0) assert.throws(() => decoder.decode(broken), RigDecodeError);
  }
  assert.equal(decoder.heapUsed(), heap, 'bytes allocated in the C heap are unchanged');
  assert.equal(decoder.memoryBytes, memory, 'the WASM memory did not grow');
  assert.equal(decoder.liveSegments, 0);
  decoder.destroy();
});

test('decodeEach, decodeMany and stream free every segment, also on errors and early exit', async () => {
  const decoder = await createDecoder();
  const a = ballSegment(tmp.dir, 10);
  const inputs = Array.from({ length: 50 }, () => a.json);
  decoder.decode(a.json).free();  // the first decode allocates the parser, kept for reuse
  const heap = decoder.heapUsed();

  const lengths = decoder.decodeEach(inputs, (segment) => segment.rigs[0].loc.length);
  assert.deepEqual(lengths, new Array(50).fill(30));
  assert.throws(() => decoder.decodeEach(inputs, () => { throw new Error('stop'); }), /stop/);

  const copies = decoder.decodeMany(inputs);
  assert.equal(copies.length, 50);
  assert.equal(firstBitDifference(copies[49].rigs[0].loc, a.decoded), -1);
  assert.throws(() => decoder.decodeMany([a.json, '{', a.json]), (e) => e.code === 'JSON_SYNTAX');

  async function* source() { for (const input of inputs) yield input; }
  let seen = 0;
  let previous = null;
  for await (const segment of decoder.stream(source())) {
    if (previous) assert.equal(previous.freed, true, 'the previous segment is freed when the next arrives');
    previous = segment;
    seen++;
    if (seen === 20) break;
  }
  assert.equal(seen, 20);
  assert.equal(previous.freed, true, 'breaking out of the loop frees the last segment');
  await assert.rejects(async () => { for await (const s of decoder.stream([a.json, 'x'])) void s; }, RigDecodeError);

  assert.equal(decoder.liveSegments, 0);
  decoder.decode(a.json).free();  // clears the last error's text, which the decoder keeps
  assert.equal(decoder.heapUsed(), heap);
  decoder.destroy();
});

test('destroy() frees live segments; the destroyed decoder refuses work', async () => {
  const decoder = await createDecoder();
  const segment = decoder.decode(ballSegment(tmp.dir, 10).json);
  decoder.destroy();
  decoder.destroy();
  assert.equal(segment.freed, true);
  assert.throws(() => decoder.decode('{}'), SegmentFreedError);
});
