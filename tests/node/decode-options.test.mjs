// Decode options of the npm package (docs/npm.md, "Decode options"): `fields` and `rigs` decode
// only what is asked, bit-identical to a full decode, and say what was left out; `partial` keeps
// the rigs that decode and lists the others in segment.errors; the worker pool forwards all of
// them and transfers only the decoded floats.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { createDecoder, createWorkerDecoder, RigDecodeError } from 'rigstream';
import { tempDir, randomSegment, firstBitDifference } from './helpers.mjs';

const FIELDS = ['loc', 'boneRot', 'boneOff', 'boneLen'];
let tmp, decoder, pool;
before(async () => {
  tmp = tempDir();
  decoder = await createDecoder();
  pool = await createWorkerDecoder({ workers: 1 });
});
after(() => {
  decoder.destroy();
  pool.terminate();
  tmp.cleanup();
});

// A segment of three rigs at least one of which has rotations, as text and parsed.
function segment(seed) {
  for (let s = seed; ; s += 1000) {
    const { json } = randomSegment(s, tmp.dir, { maxRigs: 4 });
    const doc = JSON.parse(json);
    if (doc.rigs.length >= 3 && doc.rigs.some((rig) => rig.numRot > 0)) return { json, doc };
  }
}

function sameBits(got, want, context) {
  assert.equal(firstBitDifference(got, want), -1, context);
}

test('fields: loc only equals the full decode\'s loc; the others are empty and said to be absent', () => {
  const { json } = segment(11);
  const full = decoder.decode(json);
  const loc = decoder.decode(json, { fields: ['loc'] });
  assert.equal(loc.rigs.length, full.rigs.length);
  loc.rigs.forEach((rig, i) => {
    sameBits(rig.loc, full.rigs[i].loc, `rigs[${i}].loc`);
    assert.deepEqual(rig.fields, ['loc']);
    assert.equal(rig.has('loc'), true);
    for (const field of ['boneRot', 'boneOff', 'boneLen']) {
      assert.equal(rig.has(field), false);
      assert.equal(rig[field].length, 0, `rigs[${i}].${field} is empty, not zeros`);
    }
    assert.deepEqual(full.rigs[i].fields, FIELDS);
  });
  const humanoid = loc.rigs.find((rig) => rig.numRot > 0);
  assert.throws(() => humanoid.sample(humanoid.startFrame),
    (e) => e instanceof RigDecodeError && e.code === 'INVALID_ARGUMENT' && /without boneRot/.test(e.message));
  if (humanoid.numRot === 20) assert.throws(() => humanoid.pose(humanoid.startFrame), /without boneRot/);
  assert.throws(() => humanoid.has('rot'), RigDecodeError);
  const copy = loc.toArrays();
  assert.equal(copy.buffer.byteLength, loc.rigs.reduce((n, rig) => n + rig.loc.length * 4, 0), 'the copy holds only loc');
  assert.deepEqual(copy.rigs[0].fields, ['loc']);
  assert.deepEqual(copy.errors, []);
  full.free();
  loc.free();
});

test('fields: a rig with no values in the fields left out still samples', () => {
  const { json } = segment(12);
  const doc = JSON.parse(json);
  doc.rigs.push({ id: 'ball-x', type: 'ball', loc: doc.rigs[0].loc });
  if (doc.rigs[0].startFrame !== undefined) Object.assign(doc.rigs.at(-1), { startFrame: doc.rigs[0].startFrame, endFrame: doc.rigs[0].endFrame });
  const loc = decoder.decode(JSON.stringify(doc), { fields: ['loc'] });
  const ball = loc.rig('ball-x');
  assert.deepEqual(ball.sample(ball.startFrame).loc, ball.loc.subarray(0, 3));
  loc.free();
});

test('rigs: by id, by type, both (union); errors the same whatever is selected', () => {
  const { json, doc } = segment(13);
  const full = decoder.decode(json);
  const second = decoder.decode(json, { rigs: [doc.rigs[1].id] });
  assert.deepEqual(second.rigs.map((rig) => rig.id), [doc.rigs[1].id]);
  for (const field of FIELDS) sameBits(second.rigs[0][field], full.rigs[1][field], field);
  const type = doc.rigs[0].type;
  const byType = decoder.decode(json, { rigs: { types: [type], ids: [doc.rigs[1].id] } });
  const want = doc.rigs.filter((rig, i) => rig.type === type || i === 1).map((rig) => rig.id);
  assert.deepEqual(byType.rigs.map((rig) => rig.id), want);
  for (const s of [full, second, byType]) s.free();

  const broken = JSON.parse(json);
  broken.rigs[2].numRot = 'twenty';
  const text = JSON.stringify(broken);
  const strict = (() => { try { decoder.decode(text); } catch (e) { return e; } })();
  assert.equal(strict.code, 'WRONG_TYPE');
  for (const options of [{ fields: ['loc'] }, { fields: [] }, { rigs: [doc.rigs[0].id] }, { rigs: { types: ['nothing'] } }, { partial: true }]) {
    assert.throws(() => decoder.decode(text, options), (e) => e.code === strict.code && e.path === strict.path && e.message === strict.message, JSON.stringify(options));
  }
});

test('options are checked; the decoder goes back to its defaults for a call without them', () => {
  const { json } = segment(14);
  for (const options of [{ fields: ['rot'] }, { fields: 'loc' }, { rigs: 'a' }, { rigs: [1] }, { rigs: ['a\0b'] }, { partial: 1 }, null]) {
    assert.throws(() => decoder.decode(json, options), (e) => e instanceof RigDecodeError && e.code === 'INVALID_ARGUMENT', JSON.stringify(options));
  }
  const some = decoder.decode(json, { fields: ['boneLen'], rigs: ['nobody'] });
  assert.equal(some.rigs.length, 0);
  some.free();
  const all = decoder.decode(json);
  assert.ok(all.rigs.length >= 3);
  assert.deepEqual(all.rigs[0].fields, FIELDS);
  all.free();
});

test('partial: a corrupt rig stream drops that rig only, the others bit-identical; strict fails as before', () => {
  const { json, doc } = segment(15);
  const bad = structuredClone(doc);
  bad.rigs[1].loc = bad.rigs[1].loc.slice(0, 8);  // a stream cut short
  const text = JSON.stringify(bad);
  const strictError = (() => { try { decoder.decode(text); } catch (e) { return e; } })();
  assert.ok(strictError instanceof RigDecodeError);
  assert.equal(strictError.path, 'rigs[1].loc');
  const without = structuredClone(doc);
  without.rigs.splice(1, 1);
  const reference = decoder.decode(JSON.stringify(without));
  const kept = decoder.decode(text, { partial: true });
  assert.deepEqual(kept.rigs.map((rig) => rig.id), reference.rigs.map((rig) => rig.id));
  kept.rigs.forEach((rig, i) => {
    for (const field of FIELDS) sameBits(rig[field], reference.rigs[i][field], `${rig.id}.${field}`);
  });
  assert.deepEqual(kept.errors, [{ id: doc.rigs[1].id, code: strictError.code, path: 'rigs[1].loc', message: strictError.detail }]);
  assert.ok(Object.isFrozen(kept.errors));
  assert.deepEqual(kept.toArrays().errors, kept.errors);
  assert.deepEqual(reference.errors, []);
  kept.free();
  reference.free();
  assert.throws(() => decoder.decode(text), (e) => e.code === strictError.code && e.path === strictError.path);
  void json;
});

test('worker pool: fields, rigs and partial reach the worker; the transfer holds only decoded floats', async () => {
  const { json, doc } = segment(16);
  const local = decoder.decode(json, { fields: ['loc'], rigs: [doc.rigs[0].id, doc.rigs[2].id] });
  const copy = await pool.decode(json, { fields: ['loc'], rigs: [doc.rigs[0].id, doc.rigs[2].id] });
  assert.deepEqual(copy.rigs.map((rig) => rig.id), [doc.rigs[0].id, doc.rigs[2].id]);
  copy.rigs.forEach((rig, i) => {
    assert.deepEqual(rig.fields, ['loc']);
    sameBits(rig.loc, local.rigs[i].loc, `rigs[${i}].loc`);
    assert.equal(rig.boneRot.length, 0);
  });
  assert.equal(copy.buffer.byteLength, (copy.rigs[0].loc.length + copy.rigs[1].loc.length) * 4);
  local.free();

  const bad = structuredClone(doc);
  bad.rigs[0].loc = '!!!!';
  const text = JSON.stringify(bad);
  const partial = await pool.decode(text, { partial: true });
  assert.equal(partial.rigs.length, doc.rigs.length - 1);
  assert.deepEqual(partial.errors.map((e) => [e.code, e.path]), [['BASE64_INVALID', 'rigs[0].loc']]);
  await assert.rejects(pool.decode(text), (e) => e instanceof RigDecodeError && e.code === 'BASE64_INVALID' && e.path === 'rigs[0].loc');
  await assert.rejects(pool.decode(json, { fields: ['nope'] }), (e) => e instanceof RigDecodeError && e.code === 'INVALID_ARGUMENT');
});

test('metrics: a loc-only segment adds like the full one', () => {
  const { json } = segment(17);
  const full = decoder.decode(json);
  const a = decoder.createMetrics();
  a.add(full);
  full.free();
  const loc = decoder.decode(json, { fields: ['loc'] });
  const b = decoder.createMetrics();
  b.add(loc);
  assert.equal(b.json(), a.json());
  loc.free();
  a.destroy();
  b.destroy();
});

test('input written once into the decoder\'s buffer: reused for small inputs, freed after big ones', () => {
  const { json } = segment(18);
  const local = decoder.decode(json);  // sizes the buffer and the parser
  local.free();
  const heap = decoder.heapUsed();
  for (const input of [json, new TextEncoder().encode(json)]) decoder.decode(input).free();
  assert.equal(decoder.heapUsed(), heap, 'a small input reuses the buffer: nothing new allocated');
  const big = json.slice(0, -1) + ' '.repeat(5 << 20) + '}';  // above the 4 MiB kept between decodes
  for (const input of [big, new TextEncoder().encode(big)]) {
    const segmentBig = decoder.decode(input);
    assert.equal(segmentBig.rigs.length, JSON.parse(json).rigs.length);
    segmentBig.free();
    assert.ok(decoder.heapUsed() < heap + (1 << 20), `a big input's buffer is freed (${decoder.heapUsed()} vs ${heap})`);
  }
  const again = decoder.decode(json);
  assert.ok(again.rigs.length >= 3);
  again.free();
});
