// Decoded values equal libzfp's bit for bit: segments from an independent generator (the `zfp`
// command-line tool, i.e. libzfp, plus JSON and base64 written here), both module variants, every
// zfp mode, float32 and float64 streams, 1D/2D/3D layouts, per-rig frame ranges, the `rot` alias.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { createDecoder, simdSupported } from 'rigstream';
import { bothModules, randomSegment, firstBitDifference } from './helpers.mjs';

const FIELDS = ['loc', 'boneRot', 'boneOff', 'boneLen'];
const modules = bothModules();
const { decoders } = modules;

function assertSegmentEquals(segment, expected, context) {
  assert.equal(segment.version, expected.version, context);
  assert.equal(segment.startFrame, expected.startFrame, context);
  assert.equal(segment.endFrame, expected.endFrame, context);
  assert.equal(segment.fps, expected.fps, context);
  assert.equal(segment.rigs.length, expected.rigs.length, context);
  segment.rigs.forEach((rig, i) => {
    const want = expected.rigs[i];
    for (const key of ['id', 'type', 'name', 'startFrame', 'endFrame', 'numRot', 'numOff', 'numLen']) {
      assert.equal(rig[key], want[key], `${context} rigs[${i}].${key}`);
    }
    assert.equal(rig.frameCount, want.endFrame - want.startFrame + 1);
    for (const field of FIELDS) {
      const got = rig[field];
      assert.ok(got instanceof Float32Array, `${context} rigs[${i}].${field} is a Float32Array`);
      assert.equal(got.length, want[field].length, `${context} rigs[${i}].${field} length`);
      const at = firstBitDifference(got, want[field]);
      assert.equal(at, -1, `${context} rigs[${i}].${field}[${at}]: got ${got[at]}, libzfp ${want[field][at]}`);
    }
  });
}

test('SIMD is chosen where the engine validates it', async () => {
  const decoder = await createDecoder();
  assert.equal(decoder.variant, simdSupported() ? 'simd' : 'scalar');
  decoder.destroy();
});

for (let seed = 1; seed <= 16; seed++) {
  test(`random segment ${seed} decodes to libzfp's values in every variant`, () => {
    const { json, expected } = randomSegment(seed, modules.tmp.dir);
    for (const [variant, decoder] of Object.entries(decoders)) {
      const segment = decoder.decode(json);
      try {
        assertSegmentEquals(segment, expected, `seed ${seed} ${variant}`);
      } finally {
        segment.free();
      }
    }
  });
}

test('string, Uint8Array, ArrayBuffer and DataView inputs decode alike', () => {
  const { json, expected } = randomSegment(99, modules.tmp.dir, { maxRigs: 2 });
  const bytes = new TextEncoder().encode(json);
  const padded = new Uint8Array(bytes.length + 7);
  padded.set(bytes, 3);
  const inputs = [json, bytes, bytes.slice().buffer, new DataView(padded.buffer, 3, bytes.length), padded.subarray(3, 3 + bytes.length)];
  for (const input of inputs) {
    const segment = decoders.scalar.decode(input);
    assertSegmentEquals(segment, expected, `input ${Object.prototype.toString.call(input)}`);
    segment.free();
  }
});

test('a larger segment (23 rigs, 300 frames) matches libzfp', () => {
  const { json, expected } = randomSegment(2024, modules.tmp.dir, { maxRigs: 23, maxFrames: 300 });
  for (const decoder of Object.values(decoders)) {
    const segment = decoder.decode(json);
    assertSegmentEquals(segment, expected, `big ${decoder.variant}`);
    segment.free();
  }
});
