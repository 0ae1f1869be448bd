// Hostile input through the npm package (SECURITY.md, "npm package" row): the fuzz corpus, the JSONTestSuite
// files, every truncation and many corruptions of valid segments, and tiny inputs claiming huge
// counts. Each either decodes or throws RigDecodeError with a documented code (never a
// WebAssembly RuntimeError or an abort); 10,000 failing decodes leave the C heap and the WASM
// memory where they were; and the decoder keeps decoding valid segments exactly after failures.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync, readdirSync, existsSync } from 'node:fs';
import { join } from 'node:path';
import { createDecoder, RigDecodeError, simdSupported } from 'rigstream';
import { ROOT, random } from './helpers.mjs';

const CODES = new Set(['INPUT_TOO_LARGE', 'JSON_SYNTAX', 'MISSING_KEY', 'WRONG_TYPE', 'BAD_VALUE',
  'UNSUPPORTED_VERSION', 'BAD_FRAME_RANGE', 'COUNT_MISMATCH', 'LIMIT_EXCEEDED', 'BASE64_INVALID',
  'ZFP_BAD_MAGIC', 'ZFP_BAD_HEADER', 'ZFP_TRUNCATED', 'ZFP_TRAILING_DATA', 'OUT_OF_MEMORY',
  'INVALID_ARGUMENT']);
const FIELDS = ['loc', 'boneRot', 'boneOff', 'boneLen'];
const SEGMENT_CORPUS = join(ROOT, 'fuzz/corpus/segment');
const JSON_SUITE = join(ROOT, '../shared/data/json-test-suite');

const filesIn = (dir, filter = () => true) => (existsSync(dir)
  ? readdirSync(dir).filter(filter).sort().map((name) => ({ name, bytes: new Uint8Array(readFileSync(join(dir, name))) }))
  : []);

// Valid segments made by the project's encoder (fuzz/make_seeds.cpp), checked in with the corpus.
const valid = filesIn(SEGMENT_CORPUS, (name) => name.startsWith('seg-'));
const corpus = [...filesIn(SEGMENT_CORPUS), ...filesIn(JSON_SUITE, (name) => name.endsWith('.json'))];

const decoders = {};
before(async () => {
  decoders.scalar = await createDecoder({ simd: false });
  if (simdSupported()) decoders.simd = await createDecoder({ simd: true });
});
after(() => { for (const d of Object.values(decoders)) d.destroy(); });

// Decodes and frees; returns null on success or the thrown RigDecodeError, failing on anything else.
function attempt(decoder, input, what) {
  try {
    const segment = decoder.decode(input);
    for (const rig of segment.rigs) for (const f of FIELDS) assert.ok(rig[f] instanceof Float32Array, what);
    segment.free();
    return null;
  } catch (error) {
    assert.ok(error instanceof RigDecodeError, `${what}: threw ${error && error.name}: ${error && error.message}`);
    assert.ok(CODES.has(error.code), `${what}: undocumented code ${error.code}`);
    assert.equal(typeof error.path, 'string', what);
    return error;
  }
}

// Every field of every rig of a decoded segment, copied out.
function snapshot(decoder, bytes) {
  const segment = decoder.decode(bytes);
  const out = segment.rigs.map((rig) => FIELDS.map((f) => Array.from(rig[f])));
  segment.free();
  return out;
}

// Proper prefixes that lose more than trailing whitespace (so none is still the whole document).
function* truncations(bytes) {
  let end = bytes.length;
  while (end > 0 && [0x20, 0x0a, 0x0d, 0x09].includes(bytes[end - 1])) end--;
  const step = Math.max(1, Math.floor(end / 400));
  for (let n = 0; n < end; n += step) yield bytes.subarray(0, n);
}

function* corruptions(bytes, seed, count) {
  const rng = random(seed);
  for (let i = 0; i < count; i++) {
    const copy = bytes.slice();
    for (let k = rng.int(1, 4); k > 0; k--) copy[rng.int(0, copy.length - 1)] = rng.int(0, 255);
    yield copy;
  }
}

const encoder = new TextEncoder();
// 2^20 frames x 1000 rotations: billions of values claimed by a few hundred bytes (its loc
// stream is a libzfp header claiming 3 x 2^20 values; fuzz/make_seeds.cpp writes it).
const billions = readFileSync(join(SEGMENT_CORPUS, 'bad-billions.json'), 'utf8');
const hostileTexts = [
  billions,
  '{"version":"0.3.0","header":{"startFrame":-9223372036854775808,"endFrame":9223372036854775807,"fps":30},"rigs":[]}',
  '{"version":"0.3.0","header":{"startFrame":0,"endFrame":2147483648,"fps":30},"rigs":[{"id":"a","loc":""}]}',
  `{"version":"0.3.0","x":${'['.repeat(100000)}${']'.repeat(100000)},"header":{"startFrame":0,"endFrame":0,"fps":30},"rigs":[]}`,
  `{"x":${'{"a":'.repeat(50000)}`,
  '{"version":"0.3.0","header":{"startFrame":0,"endFrame":0,"fps":30},"rigs":[{"id":"a","numRot":4294967296}]}',
  '',
  '\u0000',
  '\ufeff{}',
];

test('valid corpus segments decode on every variant', () => {
  assert.ok(valid.length >= 5, `expected project-made segments in ${SEGMENT_CORPUS}`);
  for (const [variant, decoder] of Object.entries(decoders)) {
    for (const { name, bytes } of valid) assert.equal(attempt(decoder, bytes, `${variant} ${name}`), null);
  }
});

test('every corpus file, truncation and corruption decodes or throws RigDecodeError', () => {
  assert.ok(corpus.length > 100, 'the JSONTestSuite files should be in ../shared/data');
  for (const [variant, decoder] of Object.entries(decoders)) {
    let failures = 0;
    for (const { name, bytes } of corpus) if (attempt(decoder, bytes, `${variant} ${name}`)) failures++;
    for (const { name, bytes } of valid) {
      for (const cut of truncations(bytes)) {
        const error = attempt(decoder, cut, `${variant} ${name} cut at ${cut.length}`);
        assert.ok(error, `${variant} ${name} cut at ${cut.length} decoded`);
        failures++;
      }
      for (const bad of corruptions(bytes, bytes.length, 200)) if (attempt(decoder, bad, `${variant} ${name} corrupted`)) failures++;
    }
    for (const text of hostileTexts) {
      const error = attempt(decoder, text, `${variant} hostile ${text.slice(0, 60)}`);
      assert.ok(error, `${variant}: hostile text decoded: ${text.slice(0, 60)}`);
      failures++;
    }
    assert.ok(failures > 1000, `${variant}: only ${failures} inputs failed`);
  }
});

test('hostile claims fail with their exact codes and paths', () => {
  for (const decoder of Object.values(decoders)) {
    assert.ok(billions.length < 1024);
    const claim = attempt(decoder, billions, 'billions');
    // its loc header claims 3 x 2^20 values in a few bytes: caught before anything is allocated
    assert.deepEqual([claim.code, claim.path], ['ZFP_TRUNCATED', 'rigs[0].loc']);
    const heap = decoder.heapUsed();
    attempt(decoder, billions, 'billions again');
    assert.equal(decoder.heapUsed(), heap);
    const whole = attempt(decoder, hostileTexts[1], 'int64 range');
    assert.deepEqual([whole.code, whole.path], ['LIMIT_EXCEEDED', 'header.endFrame']);
    const frames = attempt(decoder, hostileTexts[2], '2^31 frames');
    assert.deepEqual([frames.code, frames.path], ['LIMIT_EXCEEDED', 'header.endFrame']);
    const deep = attempt(decoder, hostileTexts[3], 'deep nesting');
    assert.equal(deep.code, 'LIMIT_EXCEEDED');
    assert.equal(attempt(decoder, new Uint8Array(0), 'empty').code, 'JSON_SYNTAX');
  }
});

test('10,000 failing decodes leave the heap and memory flat and the decoder exact', () => {
  const inputs = [];
  for (const { bytes } of valid.slice(0, 3)) {
    inputs.push(...truncations(bytes));
    inputs.push(...corruptions(bytes, 7, 40));
  }
  inputs.push(...hostileTexts.slice(0, 3).map((t) => encoder.encode(t)));
  const failing = inputs.filter((bytes) => attempt(decoders.scalar, bytes, 'selection') !== null);
  assert.ok(failing.length >= 100, `only ${failing.length} failing inputs`);
  const reference = valid[0].bytes;
  for (const [variant, decoder] of Object.entries(decoders)) {
    const expected = snapshot(decoder, reference);
    // Warm up: the allocator and simdjson's parser buffers reach their working size. The heap
    // is read after the same failure each time (the decoder keeps the last error's message).
    for (const bytes of failing) attempt(decoder, bytes, `${variant} warm-up`);
    const heapAfterFailure = () => {
      attempt(decoder, failing[0], `${variant} reference failure`);
      return decoder.heapUsed();
    };
    const heap = heapAfterFailure();
    const memory = decoder.memoryBytes;
    for (let i = 0; i < 10000; i++) {
      const error = attempt(decoder, failing[i % failing.length], `${variant} failing #${i}`);
      assert.ok(error, `${variant}: input ${i % failing.length} decoded this time`);
      if (i % 1000 === 999) assert.deepEqual(snapshot(decoder, reference), expected, `${variant} after ${i + 1} failures`);
    }
    assert.equal(heapAfterFailure(), heap, `${variant}: C heap grew across 10,000 failures`);
    assert.equal(decoder.memoryBytes, memory, `${variant}: WASM memory grew across 10,000 failures`);
    assert.equal(decoder.liveSegments, 0);
    assert.deepEqual(snapshot(decoder, reference), expected);
  }
});

test('JS limits options change the caps; bad values are RigDecodeError INVALID_ARGUMENT', async () => {
  const [twoRigs] = valid.filter((v) => v.name === 'seg-accuracy.json');
  assert.ok(twoRigs, 'seg-accuracy.json (two rigs) in the corpus');
  const strict = await createDecoder({ simd: false, limits: { maxRigs: 1 } });
  try {
    assert.equal(strict.limits.maxRigs, 1);
    const error = attempt(strict, twoRigs.bytes, 'maxRigs 1');
    assert.deepEqual([error.code, error.path], ['LIMIT_EXCEEDED', 'rigs']);
  } finally {
    strict.destroy();
  }
  const tiny = await createDecoder({ simd: false, limits: { maxInputBytes: 10 } });
  try {
    assert.equal(attempt(tiny, twoRigs.bytes, 'maxInputBytes 10').code, 'INPUT_TOO_LARGE');
    assert.equal(attempt(tiny, '{"a":"bcd"}', '11 characters').code, 'INPUT_TOO_LARGE');
    assert.deepEqual([attempt(tiny, '{"a":"bc"}', '10 characters').code, attempt(tiny, '{"a":"bc"}', '').path],
      ['MISSING_KEY', 'version']);
  } finally {
    tiny.destroy();
  }
  for (const bad of [-1, 1.5, Number.NaN, 2 ** 32]) {
    await assert.rejects(createDecoder({ simd: false, limits: { maxRigs: bad } }),
      (e) => e instanceof RigDecodeError && e.code === 'INVALID_ARGUMENT', `maxRigs ${bad}`);
  }
  await assert.rejects(createDecoder({ simd: false, limits: { noSuchLimit: 1 } }),
    (e) => e instanceof RigDecodeError && e.code === 'INVALID_ARGUMENT');
});
