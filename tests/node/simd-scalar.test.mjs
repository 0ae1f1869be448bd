// The two modules agree on damaged input: rigstream-simd.wasm decodes base64 and finds the payload
// strings it cuts out of the JSON (docs/format.md, "How a segment is parsed") 16 bytes at a time,
// rigstream-scalar.wasm one at a time (src/simd/simd.h); both must give the same segment or the
// same error (code, path, message with its offsets) for every damage near and inside payloads.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { bothModules, randomSegment, random } from './helpers.mjs';

const modules = bothModules();
const { decoders } = modules;

// What a decode gives, as plain data: the error, or every rig's values.
function outcome(decoder, text) {
  let segment;
  try {
    segment = decoder.decode(text);
  } catch (error) {
    return { code: error.code, path: error.path, message: error.message };
  }
  try {
    return { rigs: segment.rigs.map((rig) => [rig.id, rig.name, [...rig.loc], [...rig.boneRot], [...rig.boneOff], [...rig.boneLen]]) };
  } finally {
    segment.free();
  }
}

// Positions to damage: every character within 20 of a quote (payload starts and ends) and some
// random others, most of them inside the long payload strings.
function positions(text, rng) {
  const chosen = new Set();
  for (let q = text.indexOf('"'); q >= 0; q = text.indexOf('"', q + 1)) {
    for (let p = Math.max(0, q - 20); p <= Math.min(text.length - 1, q + 20); p++) chosen.add(p);
  }
  for (let i = 0; i < 400; i++) chosen.add(Math.floor(rng() * text.length));
  return [...chosen].sort((a, b) => a - b);
}

const DAMAGE = ['"', '\\', ':', ' ', '=', '+', '/', '@', '[', '`', '{', '-', '_', '\u0001', '\u007f', 'é', '\u0000'];

test('the SIMD and scalar modules give the same results on segments damaged near and inside payloads', (t) => {
  if (!decoders.simd) return t.skip('no WASM SIMD in this engine');
  for (let seed = 1; seed <= 3; seed++) {
    const { json } = randomSegment(seed, modules.tmp.dir, { maxRigs: 2, maxFrames: 12 });
    const rng = random(seed * 7919).next;
    assert.deepEqual(outcome(decoders.simd, json), outcome(decoders.scalar, json), `seed ${seed} undamaged`);
    let compared = 0;
    for (const at of positions(json, rng)) {
      const damage = DAMAGE[Math.floor(rng() * DAMAGE.length)];
      for (const text of [json.slice(0, at) + damage + json.slice(at + 1), json.slice(0, at) + json.slice(at + 1)]) {
        const simd = outcome(decoders.simd, text), scalar = outcome(decoders.scalar, text);
        assert.deepEqual(simd, scalar, `seed ${seed}, ${JSON.stringify(damage)} at ${at}`);
        compared++;
      }
    }
    assert.ok(compared > 500, `${compared} damaged segments compared`);
  }
});
