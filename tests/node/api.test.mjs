// The package surface: resolution through `exports`, the module's exact imports and exports,
// construction only through `await createDecoder()`, options and limits, input types, error codes.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync, existsSync } from 'node:fs';
import { join } from 'node:path';
import { createRequire } from 'node:module';
import * as rigstream from 'rigstream';
import { createDecoder, RigDecodeError } from 'rigstream';
import { ROOT, tempDir, ballSegment, firstBitDifference, zfpCompress } from './helpers.mjs';

let tmp;
before(() => { tmp = tempDir(); });
after(() => tmp.cleanup());

const CODE_NAMES = ['OK', 'INPUT_TOO_LARGE', 'JSON_SYNTAX', 'MISSING_KEY', 'WRONG_TYPE', 'BAD_VALUE',
  'UNSUPPORTED_VERSION', 'BAD_FRAME_RANGE', 'COUNT_MISMATCH', 'LIMIT_EXCEEDED', 'BASE64_INVALID',
  'ZFP_BAD_MAGIC', 'ZFP_BAD_HEADER', 'ZFP_TRUNCATED', 'ZFP_TRAILING_DATA', 'OUT_OF_MEMORY', 'INVALID_ARGUMENT'];

test('"rigstream" resolves through the exports map to dist/, with types for each entry', () => {
  const pkg = JSON.parse(readFileSync(join(ROOT, 'package.json'), 'utf8'));
  const dist = (file) => new URL(`dist/${file}`, `file://${ROOT}/`).href;
  assert.equal(pkg.type, 'module');
  // Node.js takes the `node` condition; browsers and bundlers the `default` one.
  assert.equal(import.meta.resolve('rigstream'), dist('node.js'));
  assert.equal(import.meta.resolve('rigstream/worker'), dist('worker-node.js'));
  assert.equal(import.meta.resolve('rigstream/inline'), dist('inline.js'));
  assert.equal(import.meta.resolve('rigstream/dist/rigstream-simd.wasm'), dist('rigstream-simd.wasm'));
  assert.equal(pkg.exports['.'].default, './dist/index.js');
  assert.equal(pkg.exports['./worker'].default, './dist/worker.js');
  for (const entry of ['.', './worker', './inline']) {
    for (const file of Object.values(pkg.exports[entry])) {
      assert.ok(existsSync(join(ROOT, file)), `${entry} -> ${file} exists`);
    }
  }
  assert.equal(pkg.exports['./three'].default, './web/three/index.js');
  assert.deepEqual(pkg.dependencies, undefined, 'no run-time dependency');
  assert.deepEqual(Object.keys(pkg.peerDependencies).sort(), ['@types/three', 'three', 'uplot'], 'three (./three) and uplot (./dashboard) are the app\'s own');
  assert.equal(pkg.peerDependenciesMeta.three.optional, true, 'the decoder alone needs no three');
  assert.equal(pkg.peerDependenciesMeta.uplot.optional, true, 'only the dashboard needs uplot');
  const require = createRequire(import.meta.url);
  assert.throws(() => require.resolve('rigstream/dist/runtime.js'), /not exported|ERR_PACKAGE_PATH_NOT_EXPORTED/i);
});

test('the module exports every rigstream.h function (the generated WASM_EXPORTS) and imports only the runtime', async () => {
  const { WASM_EXPORTS: list } = await import(join(ROOT, 'dist/constants.js'));
  const header = readFileSync(join(ROOT, 'include/rigstream/rigstream.h'), 'utf8');
  const declared = [...header.matchAll(/\b(rs_[a-z_]+)\(/g)].map((m) => m[1]);
  assert.deepEqual([...new Set(declared)].sort(), [...list].sort(), 'every rigstream.h function is exported');
  const { EXPECTED_IMPORTS } = await import(join(ROOT, 'dist/runtime.js'));
  for (const variant of ['simd', 'scalar']) {
    const module = new WebAssembly.Module(readFileSync(join(ROOT, `dist/rigstream-${variant}.wasm`)));
    const exports = WebAssembly.Module.exports(module).map((e) => e.name)
      .filter((name) => !['memory', '__wasm_call_ctors', '__indirect_function_table'].includes(name));
    assert.deepEqual(exports.sort(), [...list].sort(), `${variant} exports`);
    const imports = WebAssembly.Module.imports(module).map((e) => `${e.module}.${e.name}`);
    for (const name of imports) assert.ok(EXPECTED_IMPORTS.includes(name), `${variant} imports ${name}`);
  }
  const simd = readFileSync(join(ROOT, 'dist/rigstream-simd.wasm'));
  const scalar = readFileSync(join(ROOT, 'dist/rigstream-scalar.wasm'));
  assert.ok(WebAssembly.validate(scalar) && WebAssembly.validate(simd));
  assert.notDeepEqual(simd, scalar, 'the two variants differ');
});

test('calling before ready is impossible: only a promise of a decoder is exported', async () => {
  assert.deepEqual(Object.keys(rigstream).sort(), ['DEFAULT_BONE_LENGTHS', 'DEFAULT_LIMITS', 'DEFAULT_OFFSETS',
    'ERROR_CODES', 'FIELD_NAMES', 'FIELD_VALUES', 'HUMANOID_JOINTS', 'HUMANOID_JOINT_COUNT', 'HUMANOID_PARENTS',
    'HUMANOID_REST_ROTATIONS', 'LIMIT_NAMES', 'OFFSET_BASE_JOINTS', 'OFFSET_FRAME_JOINTS', 'OFFSET_JOINTS', 'RIG_FIGURES', 'TEAM_FIGURES',
    'RigDecodeError', 'SegmentFreedError',
    'createDecoder', 'createPose', 'createWorkerDecoder', 'normalizeQuat', 'sampleRig', 'samplePair',
    'simdSupported', 'slerpQuat'].sort());
  const entries = await Promise.all(['dist/index.js', 'dist/inline.js'].map((f) => import(join(ROOT, f))));
  for (const entry of entries) assert.deepEqual(Object.keys(entry).sort(), Object.keys(rigstream).sort(), 'every entry has the same API');
  const pending = createDecoder();
  assert.ok(pending instanceof Promise);
  assert.equal(pending.decode, undefined);
  const decoder = await pending;
  const Decoder = decoder.constructor;
  assert.throws(() => new Decoder(), /createDecoder/);
  const segment = decoder.decode(ballSegment(tmp.dir, 4).json);
  assert.throws(() => new segment.constructor(), TypeError);
  assert.throws(() => new segment.rigs[0].constructor(), TypeError);
  segment.free();
  decoder.destroy();
});

test('error codes: the C++ names (rs_error_code_name) are the generated ERROR_CODES and its type', async () => {
  const { instantiate } = await import(join(ROOT, 'dist/runtime.js'));
  const { exports, memory } = await instantiate(new WebAssembly.Module(readFileSync(join(ROOT, 'dist/rigstream-scalar.wasm'))));
  const name = (code) => {
    const heap = new Uint8Array(memory.buffer);
    let end = exports.rs_error_code_name(code);
    const start = end;
    while (heap[end] !== 0) end++;
    return new TextDecoder().decode(heap.subarray(start, end));
  };
  assert.deepEqual(CODE_NAMES.map((_, code) => name(code)), CODE_NAMES);
  assert.equal(name(CODE_NAMES.length), 'UNKNOWN');
  assert.equal(name(-1), 'UNKNOWN');
  assert.deepEqual(rigstream.ERROR_CODES, CODE_NAMES);
  const types = readFileSync(join(ROOT, 'dist/constants.d.ts'), 'utf8');
  const union = types.match(/export type ErrorCodeName =([^;]*);/)[1].match(/'[A-Z_0-9]+'/g).map((s) => s.slice(1, -1));
  assert.deepEqual(union, CODE_NAMES, 'ErrorCodeName lists every code, in order');
});

test('limits: applied, reported, and checked before the input is copied', async () => {
  const decoder = await createDecoder({ limits: { maxInputBytes: 1000, maxFrames: 10 } });
  assert.equal(decoder.limits.maxInputBytes, 1000);
  assert.equal(decoder.limits.maxFrames, 10);
  const big = ballSegment(tmp.dir, 30);
  assert.throws(() => decoder.decode('x'.repeat(1001)), (e) => e.code === 'INPUT_TOO_LARGE' && e.path === '');
  assert.throws(() => decoder.decode(new Uint8Array(1001)), (e) => e.code === 'INPUT_TOO_LARGE');
  assert.throws(() => decoder.decode(big.json), (e) => e.code === 'INPUT_TOO_LARGE' || e.code === 'LIMIT_EXCEEDED');
  decoder.destroy();
  const frames = await createDecoder({ limits: { maxFrames: 10 } });
  assert.throws(() => frames.decode(big.json), (e) => e.code === 'LIMIT_EXCEEDED' && e.path.startsWith('header'));
  frames.destroy();
  await assert.rejects(createDecoder({ limits: { maxRigs: -1 } }), (e) => e.code === 'INVALID_ARGUMENT');
  await assert.rejects(createDecoder({ limits: { maxRigs: 1.5 } }), (e) => e.code === 'INVALID_ARGUMENT');
  await assert.rejects(createDecoder({ limits: { maxTotalValues: 2 ** 40 } }), (e) => e.code === 'INVALID_ARGUMENT');
  await assert.rejects(createDecoder({ limits: { nope: 1 } }), (e) => e.code === 'INVALID_ARGUMENT');
  await assert.rejects(createDecoder({ limits: { maxJsonDepth: 1025 } }), (e) => e.code === 'INVALID_ARGUMENT');
  const deep = await createDecoder({ limits: { maxJsonDepth: 1024 } });
  assert.equal(deep.limits.maxJsonDepth, 1024);
  const nested = (depth) => JSON.stringify({ ...big.doc, extra: JSON.parse('['.repeat(depth) + ']'.repeat(depth)) });
  deep.decode(nested(1000)).free();
  assert.throws(() => deep.decode(nested(1100)), (e) => e.code === 'LIMIT_EXCEEDED' || e.code === 'JSON_SYNTAX');
  deep.destroy();
  // LIMIT_NAMES lists exactly the limits a decoder reports, and each one can be set.
  const reported = await createDecoder();
  assert.deepEqual([...rigstream.LIMIT_NAMES].sort(), Object.keys(reported.limits).sort());
  reported.destroy();
  for (const name of rigstream.LIMIT_NAMES) {
    const one = await createDecoder({ limits: { [name]: 7 } });
    assert.equal(one.limits[name], 7, name);
    one.destroy();
  }
  assert.throws(() => { rigstream.LIMIT_NAMES.push('x'); }, TypeError);
});

test('strictVersion: false accepts any version string', async () => {
  const loose = await createDecoder({ strictVersion: false });
  const strict = await createDecoder();
  const { doc, decoded } = ballSegment(tmp.dir, 8);
  const text = JSON.stringify({ ...doc, version: '9.9' });
  assert.throws(() => strict.decode(text), (e) => e.code === 'UNSUPPORTED_VERSION' && e.path === 'version');
  const segment = loose.decode(text);
  assert.equal(segment.version, '9.9');
  assert.equal(firstBitDifference(segment.rigs[0].loc, decoded), -1);
  segment.free();
  loose.destroy();
  strict.destroy();
});

test('bad arguments throw INVALID_ARGUMENT; hostile bytes throw RigDecodeError, never crash', async () => {
  const decoder = await createDecoder();
  for (const bad of [undefined, null, 42, {}, [1, 2]]) {
    assert.throws(() => decoder.decode(bad), (e) => e instanceof RigDecodeError && e.code === 'INVALID_ARGUMENT');
  }
  assert.throws(() => decoder.decode(''), (e) => e.code === 'JSON_SYNTAX');
  assert.throws(() => decoder.decode(new Uint8Array([0xff, 0xfe, 0x00])), (e) => e.code === 'JSON_SYNTAX');
  const { json, decoded } = ballSegment(tmp.dir, 30);
  const bytes = new TextEncoder().encode(json);
  let state = 12345;
  for (let i = 0; i < 300; i++) {
    const mutated = bytes.slice(0, 1 + ((i * 7919) % bytes.length));
    for (let k = 0; k < 3; k++) {
      state = (state * 1103515245 + 12345) >>> 0;
      mutated[state % mutated.length] = state >>> 24;
    }
    try {
      decoder.decode(mutated).free();
    } catch (error) {
      assert.ok(error instanceof RigDecodeError, String(error));
      assert.ok(CODE_NAMES.includes(error.code), error.code);
      assert.equal(typeof error.path, 'string');
    }
  }
  const segment = decoder.decode(json);
  assert.equal(firstBitDifference(segment.rigs[0].loc, decoded), -1);
  segment.free();
  decoder.destroy();
});

test('strings may hold any Unicode; JSON escapes decode', async () => {
  const decoder = await createDecoder();
  const { doc } = ballSegment(tmp.dir, 4);
  doc.rigs[0].name = 'Zoë 🏀 "quoted" \\ \u0001';
  const segment = decoder.decode(JSON.stringify(doc));
  assert.equal(segment.rigs[0].name, doc.rigs[0].name);
  assert.equal(segment.rig('ball'), segment.rigs[0]);
  assert.equal(JSON.parse(JSON.stringify(segment)).rigs[0].name, doc.rigs[0].name);
  segment.free();
  decoder.destroy();
});

// Bits of a zfp stream, least significant first within little-endian words (zfp's bit order).
function patchBits(bytes, position, count, value) {
  for (let i = 0; i < count; i++) {
    const p = position + i;
    const bit = Number((value >> BigInt(i)) & 1n);
    bytes[p >> 3] = (bytes[p >> 3] & ~(1 << (p & 7))) | (bit << (p & 7));
  }
}

test('an allocation the module cannot make: OUT_OF_MEMORY, then the trapped decoder refuses work', async () => {
  // A 1D float stream whose header claims 600 M values (2.4 GB > the 2 GiB maximum memory):
  // nx - 1 sits in 48 bits after the 32-bit magic and 4 bits of type and dimensions.
  const { stream } = zfpCompress(tmp.dir, Array.from({ length: 30 }, (_, i) => Math.sin(i)), [30], { accuracy: 1e-3 });
  const values = 600000000;
  patchBits(stream, 36, 48, BigInt(values - 1));
  const json = JSON.stringify({ version: '0.3.0', header: { startFrame: 0, endFrame: values / 3 - 1, fps: 30 },
    rigs: [{ id: 'x', loc: Buffer.from(stream).toString('base64') }] });
  const decoder = await createDecoder({ limits: { maxFrames: 2 ** 30, maxValuesPerField: 2 ** 30 - 1, maxTotalValues: 2 ** 30 - 1 } });
  const small = ballSegment(tmp.dir, 5);
  const held = decoder.decode(small.json);
  assert.throws(() => decoder.decode(json), (e) => e instanceof RigDecodeError && e.code === 'OUT_OF_MEMORY');
  // The decoder either failed cleanly (and works on) or trapped (and refuses): never wrong data.
  let works = true;
  try {
    decoder.decode(small.json).free();
  } catch (e) {
    works = false;
    assert.equal(e.code, 'OUT_OF_MEMORY');
    assert.match(e.message, /create a new decoder/);
  }
  if (works) assert.equal(firstBitDifference(held.rigs[0].loc, small.decoded), -1);
  decoder.destroy();
  assert.equal(held.freed, true);
  const fresh = await createDecoder();
  const segment = fresh.decode(small.json);
  assert.equal(firstBitDifference(segment.rigs[0].loc, small.decoded), -1);
  fresh.destroy();
});

test('a .wasm that cannot be loaded is a RigWasmLoadError naming the URL, what came back and the fix', async () => {
  const { createServer } = await import('node:http');
  // A dev server's SPA fallback: every unknown path gets the page.
  const server = createServer((req, res) => {
    res.writeHead(req.url.startsWith('/missing') ? 404 : 200, { 'content-type': 'text/html' });
    res.end('<!doctype html><html><body>app</body></html>');
  });
  await new Promise((resolve) => server.listen(0, '127.0.0.1', resolve));
  const base = `http://127.0.0.1:${server.address().port}`;
  try {
    for (const [path, status] of [['/assets/rigstream-simd.wasm', 200], ['/missing.wasm', 404]]) {
      await assert.rejects(createDecoder({ wasmUrl: base + path }), (e) => {
        assert.equal(e.name, 'RigWasmLoadError');
        assert.equal(e.code, 'WASM_LOAD');
        assert.equal(e.url, base + path);
        for (const part of [base + path, `HTTP ${status}`, 'content-type text/html', '3c 21 64 6f', '<!doctype', 'rigstream/inline', 'wasmUrl']) {
          assert.ok(e.message.includes(part), `message has ${JSON.stringify(part)}: ${e.message}`);
        }
        return true;
      });
    }
    await assert.rejects(createDecoder({ wasmBinary: new Uint8Array([1, 2, 3, 4, 5]) }),
      (e) => e.code === 'WASM_LOAD' && e.message.includes('options.wasmBinary') && e.message.includes('01 02 03 04 05'));
  } finally {
    server.close();
  }
});
