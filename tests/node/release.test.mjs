// Copies handed back with release() (wasm/spare-buffers.js): the caller's views detach at once, a
// later copy is written into the buffer (seen as a buffer longer than the copy needs), values stay
// those of libzfp for every segment size, and what cannot be reused is refused or ignored.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { createDecoder, createWorkerDecoder, FIELD_NAMES as FIELDS } from 'rigstream';
import { tempDir, randomSegment, firstBitDifference } from './helpers.mjs';

let tmp;
let segments;  // random segments of many sizes, with libzfp's values
before(() => {
  tmp = tempDir();
  segments = Array.from({ length: 12 }, (_, i) => randomSegment(900 + i, tmp.dir, { maxRigs: 4, maxFrames: 60 }));
});
after(() => tmp.cleanup());

const floatsOf = (arrays) => arrays.rigs.reduce((n, rig) => n + FIELDS.reduce((m, f) => m + rig[f].length, 0), 0);

function assertLibzfpValues(arrays, expected, what) {
  assert.equal(arrays.rigs.length, expected.rigs.length, what);
  arrays.rigs.forEach((rig, r) => {
    for (const field of FIELDS) {
      assert.equal(rig[field].buffer, arrays.buffer, `${what}: rigs[${r}].${field} views the copy's buffer`);
      assert.equal(firstBitDifference(rig[field], expected.rigs[r][field]), -1, `${what}: rigs[${r}].${field}`);
    }
  });
}

function assertDetached(arrays, what) {
  assert.equal(arrays.buffer.byteLength, 0, `${what}: the released buffer is detached`);
  for (const rig of arrays.rigs) for (const field of FIELDS) assert.equal(rig[field].length, 0, `${what}: ${field} reads as empty`);
}

// The largest segment, and one needing between a quarter of it and all of it (a spare it may take).
function bigAndSmaller(decoder) {
  const sized = segments.map((s) => ({ ...s, floats: decoder.decodeEach([s.json], (segment) => floatsOf(segment.toArrays()))[0] }))
    .sort((a, b) => b.floats - a.floats);
  const big = sized[0];
  const smaller = sized.find((s) => s.floats < big.floats && s.floats * 4 >= big.floats);
  const tiny = sized.find((s) => s.floats * 4 < big.floats);
  assert.ok(smaller && tiny, 'the random segments cover the sizes this test needs');
  return { big, smaller, tiny };
}

test('decoder.release(): views detach, the next toArrays() reuses the buffer, values stay exact', async () => {
  const decoder = await createDecoder();
  try {
    const { big, smaller, tiny } = bigAndSmaller(decoder);
    const first = decoder.decodeEach([big.json], (s) => s.toArrays())[0];
    const bigBytes = first.buffer.byteLength;
    assert.equal(bigBytes, big.floats * 4, 'a new copy is exactly as long as its floats');
    decoder.release(first);
    assertDetached(first, 'released copy');

    // toJSON() makes a copy nobody can release: it leaves the spare for toArrays().
    decoder.decodeEach([smaller.json], (s) => JSON.stringify(s));
    const reused = decoder.decodeEach([smaller.json], (s) => s.toArrays())[0];
    assert.equal(reused.buffer.byteLength, bigBytes, 'the smaller copy was written into the released buffer');
    assertLibzfpValues(reused, smaller.expected, 'copy in a reused buffer');
    assert.ok(new Uint8Array(reused.buffer, smaller.floats * 4).every((byte) => byte === 0), 'nothing of the big segment is left past the views');
    decoder.release(reused);

    const fresh = decoder.decodeEach([tiny.json], (s) => s.toArrays())[0];
    assert.equal(fresh.buffer.byteLength, tiny.floats * 4, 'a buffer over 4x the copy is not used for it');
    assertLibzfpValues(fresh, tiny.expected, 'tiny copy');

    // Many cycles over every size: each copy holds its own segment's values, never a stale one.
    for (let round = 0; round < 3; round++) {
      for (const s of segments) {
        const arrays = decoder.decodeEach([s.json], (segment) => segment.toArrays())[0];
        assertLibzfpValues(arrays, s.expected, `round ${round}`);
        decoder.release(arrays);
      }
    }
    const stillHeld = decoder.decodeEach([big.json], (s) => s.toArrays())[0];
    decoder.release(stillHeld.buffer);  // the ArrayBuffer itself works as well
    assert.equal(stillHeld.buffer.byteLength, 0);

    decoder.release(first);             // already detached: ignored
    assert.throws(() => decoder.release({ buffer: new Float32Array(4) }), /decoder\.release\(\) takes a SegmentArrays/);
    assert.throws(() => decoder.release(new Uint8Array(8)), /takes a SegmentArrays/, 'a view is not a copy');
    assert.throws(() => decoder.release(null), TypeError);
    assert.throws(() => decoder.release({ rigs: [], buffer: new SharedArrayBuffer(16) }), TypeError);
    const live = decoder.decode(big.json);
    assert.throws(() => decoder.release({ rigs: [], buffer: live.rigs[0].loc.buffer }), /cannot be detached/, 'WASM memory is refused');
    assert.ok(live.rigs[0].loc.length > 0, 'and left as it was');
    live.free();
    const pooled = Buffer.from('shared pool');
    assert.ok(pooled.buffer.byteLength > pooled.length, "a small Buffer lives in Node's shared pool");
    assert.throws(() => decoder.release(pooled.buffer), /cannot be detached/, 'the pool cannot be detached: refused');
  } finally {
    decoder.destroy();
  }
  const kept = new ArrayBuffer(64);
  decoder.release(kept);                // after destroy(): nothing is taken
  assert.equal(kept.byteLength, 64, 'a release after destroy() leaves the buffer attached');
});

test('pool.release(): released buffers travel to the worker, which writes later results into them', async () => {
  const decoder = await createDecoder();
  const { big, smaller, tiny } = bigAndSmaller(decoder);
  decoder.destroy();
  const pool = await createWorkerDecoder({ workers: 1 });
  try {
    const first = await pool.decode(big.json);
    const bigBytes = first.buffer.byteLength;
    pool.release(first);
    assertDetached(first, 'released result');
    // The buffer rides with this request; the worker writes the reply into it.
    const reused = await pool.decode(smaller.json);
    assert.equal(reused.buffer.byteLength, bigBytes, 'the reply came back in the released buffer');
    assertLibzfpValues(reused, smaller.expected, 'reply in a reused buffer');
    assert.ok(new Uint8Array(reused.buffer, smaller.floats * 4).every((byte) => byte === 0), 'nothing of the big segment is left past the views');
    pool.release(reused);
    const fresh = await pool.decode(tiny.json);
    assert.equal(fresh.buffer.byteLength, tiny.floats * 4, 'a buffer over 4x the reply is not used for it');
    assertLibzfpValues(fresh, tiny.expected, 'tiny reply');

    // Bursts of concurrent decodes with every result released: all values exact.
    for (let round = 0; round < 3; round++) {
      const results = await Promise.all(segments.map((s) => pool.decode(s.json)));
      results.forEach((arrays, i) => assertLibzfpValues(arrays, segments[i].expected, `round ${round}, segment ${i}`));
      for (const arrays of results) pool.release(arrays);
    }
    assert.throws(() => pool.release('no'), /pool\.release\(\) takes a SegmentArrays/);
  } finally {
    pool.terminate();
  }
  const kept = new ArrayBuffer(64);
  pool.release(kept);                 // after terminate(): nothing is taken
  assert.equal(kept.byteLength, 64, 'a release after terminate() leaves the buffer attached');
});
