// Segments written the way the format's reference producer writes them (docs/format.md,
// "Reference producer conventions"), decoded by the WASM package: every field one 1D zfp stream
// of doubles at accuracy 1e-4 made by libzfp itself (Debian's zfp tool), compact JSON with
// sorted keys, fps 30.0, name == id, numLen 24, rig frame ranges only where they differ, "rigs":
// null for an empty window, and both base64 variants (plain, and NUL-terminated as one platform
// library writes it). The values must be libzfp's decompression, bit for bit, in both variants.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { createDecoder, RigDecodeError } from 'rigstream';
import { tempDir, random, zfpCompress, firstBitDifference } from './helpers.mjs';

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

// Keys in sorted order at every level, compact, as nlohmann::json's default object writes them.
function sortedJson(value) {
  if (Array.isArray(value)) return `[${value.map(sortedJson).join(',')}]`;
  if (value && typeof value === 'object') {
    return `{${Object.keys(value).sort().map((k) => `${JSON.stringify(k)}:${sortedJson(value[k])}`).join(',')}}`;
  }
  return typeof value === 'number' && value === 30 ? '30.0' : JSON.stringify(value);
}

// One field as the producer encodes it: 1D doubles, accuracy 1e-4; `nul` appends the terminator.
function field(values, nul) {
  const { stream, decoded } = zfpCompress(tmp.dir, values, [values.length], { accuracy: 1e-4 }, true);
  return { text: Buffer.from(stream).toString('base64') + (nul ? '\u0000' : ''), decoded };
}

function producerSegment(nul) {
  const rng = random(41);
  const header = { startFrame: 300, endFrame: 329, fps: 30 };
  const expected = [];
  const rigs = ['home-7', 'away-3', 'ball'].map((id, r) => {
    const ball = id === 'ball';
    const start = r === 1 ? 310 : header.startFrame;   // away-3 joins late: a range of its own
    const frames = header.endFrame - start + 1;
    const numRot = ball ? 1 : 20, numOff = ball ? 0 : 4, numLen = ball ? 0 : 24;
    const loc = field(Array.from({ length: frames * 3 }, () => rng.next() * 100 - 50), nul);
    const rot = field(Array.from({ length: frames * numRot * 4 }, () => rng.next() * 2 - 1), nul);
    const rig = { id, name: id, type: ball ? 'ball' : 'humanoid', numRot, numOff, numLen, loc: loc.text, boneRot: rot.text };
    const want = { id, loc: loc.decoded, boneRot: rot.decoded, boneOff: new Float32Array(0), boneLen: new Float32Array(0) };
    if (start !== header.startFrame) Object.assign(rig, { startFrame: start, endFrame: header.endFrame });
    if (!ball) {
      const off = field(Array.from({ length: frames * numOff * 3 }, () => rng.next() * 0.4 - 0.2), nul);
      const len = field(Array.from({ length: numLen }, () => 0.05 + rng.next() * 0.4), nul);
      Object.assign(rig, { boneOff: off.text, boneLen: len.text });
      Object.assign(want, { boneOff: off.decoded, boneLen: len.decoded });
    }
    expected.push(want);
    return rig;
  });
  return { json: sortedJson({ header, rigs, version: '0.3.0' }), expected };
}

for (const nul of [false, true]) {
  test(`producer-style segment, ${nul ? 'NUL-terminated' : 'plain'} base64: values are libzfp's, bit for bit`, () => {
    const { json, expected } = producerSegment(nul);
    assert.ok(json.includes('"fps":30.0') && json.startsWith('{"header":{"endFrame":329'), 'written as the producer writes');
    if (nul) assert.ok(json.includes('\\u0000"'), 'every base64 string ends with an escaped NUL');
    const segment = decoder.decode(json);
    try {
      assert.equal(segment.fps, 30);
      assert.deepEqual(segment.rigs.map((r) => r.id), expected.map((r) => r.id));
      assert.equal(segment.rig('away-3').startFrame, 310);
      assert.equal(segment.rig('home-7').numLen, 24);
      segment.rigs.forEach((rig, i) => {
        for (const name of ['loc', 'boneRot', 'boneOff', 'boneLen']) {
          assert.equal(rig[name].length, expected[i][name].length, `${rig.id}.${name} length`);
          assert.equal(firstBitDifference(rig[name], expected[i][name]), -1, `${rig.id}.${name}`);
        }
      });
      // numLen 24 counts the offsets' lengths too: the pose uses the first 20 (docs/skeleton.md).
      assert.equal(segment.rig('home-7').pose(305).positions.length, 60);
    } finally {
      segment.free();
    }
  });
}

test('"rigs": null is a segment without rigs; a NUL anywhere but at the end stays BASE64_INVALID', () => {
  const empty = decoder.decode('{"header":{"endFrame":59,"fps":30.0,"startFrame":30},"rigs":null,"version":"0.3.0"}');
  assert.equal(empty.rigs.length, 0);
  assert.equal(empty.startFrame, 30);
  empty.free();
  const { json } = producerSegment(false);
  const doc = JSON.parse(json);
  const loc = doc.rigs[0].loc;
  for (const bad of [`${loc.slice(0, 8)}\u0000${loc.slice(8)}`, `${loc}\u0000A`, `\u0000${loc}`]) {
    doc.rigs[0].loc = bad;
    assert.throws(() => decoder.decode(JSON.stringify(doc)),
      (e) => e instanceof RigDecodeError && e.code === 'BASE64_INVALID' && e.path === 'rigs[0].loc', JSON.stringify(bad.slice(0, 12)));
  }
});
