// The WASM decoder agrees with the native one: segments written by the native encoder
// (`rigstream encode`, libzfp) decode to exactly what `rigstream dump` prints, and malformed
// segments fail with the same JSON path and message the native CLI reports.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { writeFileSync, readFileSync } from 'node:fs';
import { join } from 'node:path';
import { createDecoder, RigDecodeError } from 'rigstream';
import { random, runCli, tempDir, parseDump, firstBitDifference, ballSegment } from './helpers.mjs';

const FIELDS = ['loc', 'boneRot', 'boneOff', 'boneLen'];
let tmp;
let decoder;

before(async () => {
  tmp = tempDir();
  decoder = await createDecoder();
});
after(() => {
  decoder.destroy();
  tmp.cleanup();
});

// A random segment in the dump format (raw floats): the input of `rigstream encode`.
function randomRaw(seed) {
  const rng = random(seed);
  const startFrame = rng.int(0, 500);
  const endFrame = startFrame + rng.int(0, 59);
  const rigs = [];
  for (let r = 0, n = rng.int(1, 5); r < n; r++) {
    const numRot = rng.pick([1, 20, 3]);
    const numOff = numRot === 20 ? 4 : 0;
    const numLen = numRot === 20 ? 20 : 0;
    const frames = endFrame - startFrame + 1;
    const wave = (count, scale) => Array.from({ length: count }, (_, i) => scale * Math.sin(i * 0.05 + r + rng.next() * 0.01));
    rigs.push({
      id: `p${r}`, type: numRot === 20 ? 'humanoid' : 'ball', name: `player ${r}`,
      startFrame, endFrame, numRot, numOff, numLen,
      loc: wave(frames * 3, 30), boneRot: wave(frames * numRot * 4, 1),
      boneOff: wave(frames * numOff * 3, 0.2), boneLen: wave(numLen, 0.4),
    });
  }
  return { version: '0.3.0', startFrame, endFrame, fps: 30, rigs };
}

const ENCODINGS = [
  [], ['--mode', 'accuracy', '--tolerance', '1e-3', '--layout', '1d'], ['--mode', 'precision', '--precision', '16'],
  ['--mode', 'rate', '--rate', '10', '--layout', '2d'], ['--mode', 'reversible'], ['--double', '--layout', '3d'],
];

ENCODINGS.forEach((options, index) => {
  test(`native encode ${options.join(' ') || '(defaults)'} -> WASM equals rigstream dump bit for bit`, () => {
    const rawPath = join(tmp.dir, `raw-${index}.json`);
    const segPath = join(tmp.dir, `seg-${index}.json`);
    writeFileSync(rawPath, JSON.stringify(randomRaw(index + 7)));
    const encoded = runCli(['encode', rawPath, '-o', segPath, ...options]);
    assert.equal(encoded.status, 0, encoded.stderr);
    const dumped = runCli(['dump', segPath]);
    assert.equal(dumped.status, 0, dumped.stderr);
    const native = parseDump(dumped.stdout);
    const segment = decoder.decode(readFileSync(segPath));
    try {
      for (const key of ['version', 'startFrame', 'endFrame', 'fps']) assert.equal(segment[key], native[key]);
      assert.equal(segment.rigs.length, native.rigs.length);
      segment.rigs.forEach((rig, i) => {
        for (const key of ['id', 'type', 'name', 'startFrame', 'endFrame', 'numRot', 'numOff', 'numLen']) {
          assert.equal(rig[key], native.rigs[i][key], `rigs[${i}].${key}`);
        }
        for (const field of FIELDS) {
          const at = firstBitDifference(rig[field], native.rigs[i][field]);
          assert.equal(at, -1, `rigs[${i}].${field}[${at}]: wasm ${rig[field][at]}, native ${native.rigs[i][field][at]}`);
        }
      });
    } finally {
      segment.free();
    }
  });
});

// Malformed segments: [name, mutate(doc) -> text, expected code, expected path]
const BROKEN = [
  ['not JSON', () => '{"version": "0.3.0",', 'JSON_SYNTAX', ''],
  ['missing header', (d) => JSON.stringify({ ...d, header: undefined }), 'MISSING_KEY', 'header'],
  ['wrong version', (d) => JSON.stringify({ ...d, version: '0.4.0' }), 'UNSUPPORTED_VERSION', 'version'],
  ['bad base64', (d) => JSON.stringify({ ...d, rigs: [{ ...d.rigs[0], loc: 'ab$d' }] }), 'BASE64_INVALID', 'rigs[0].loc'],
  ['truncated zfp', (d) => JSON.stringify({ ...d, rigs: [{ ...d.rigs[0], loc: d.rigs[0].loc.slice(0, 40) }] }), 'ZFP_TRUNCATED', 'rigs[0].loc'],
  ['count mismatch', (d) => JSON.stringify({ ...d, header: { ...d.header, endFrame: 40 } }), 'COUNT_MISMATCH', 'rigs[0].loc'],
  ['negative numRot', (d) => JSON.stringify({ ...d, rigs: [{ ...d.rigs[0], numRot: -1 }] }), 'BAD_VALUE', 'rigs[0].numRot'],
  ['rig outside the header', (d) => JSON.stringify({ ...d, rigs: [{ ...d.rigs[0], startFrame: -5, endFrame: 24 }] }), 'BAD_FRAME_RANGE', 'rigs[0]'],
  ['loc not a string', (d) => JSON.stringify({ ...d, rigs: [{ ...d.rigs[0], loc: 5 }] }), 'WRONG_TYPE', 'rigs[0].loc'],
];

for (const [name, mutate, code, path] of BROKEN) {
  test(`malformed (${name}): ${code} at "${path}", the same error as the native CLI, and the next decode works`, () => {
    const good = ballSegment(tmp.dir, 30);
    const text = mutate(good.doc);
    const file = join(tmp.dir, 'broken.json');
    writeFileSync(file, text);
    let error;
    try {
      decoder.decode(text).free();
    } catch (e) {
      error = e;
    }
    assert.ok(error instanceof RigDecodeError, `expected a RigDecodeError, got ${error}`);
    assert.equal(error.code, code, error.message);
    assert.ok(error.path.startsWith(path), `path ${error.path} starts with ${path}`);
    const native = runCli(['dump', file]);
    assert.equal(native.status, 1);
    assert.equal(native.stdout, '');
    const line = native.stderr.trim();
    if (error.path) assert.equal(line, `rigstream: error: ${error.path}: ${error.detail}`);
    else assert.ok(line.startsWith('rigstream: error: ') && line.endsWith(error.detail), line);
    const segment = decoder.decode(good.json);
    assert.equal(firstBitDifference(segment.rigs[0].loc, good.decoded), -1);
    segment.free();
  });
}
