// The module worker entry in Node (worker_threads): decoding off the main thread returns the same
// values as a main-thread decode, transferred (not shared), and errors come back as RigDecodeError.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { Worker } from 'node:worker_threads';
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { createDecoder, createWorkerDecoder, RigDecodeError } from 'rigstream';
import { ROOT, tempDir, randomSegment, firstBitDifference } from './helpers.mjs';
import { MALFORMED_KINDS } from './workers/malformed-reply.mjs';
import { decodePacked } from '../../dist/core.js';
import { packSegmentArrays, unpackSegmentArrays } from '../../dist/packed.js';

let tmp;
before(() => { tmp = tempDir(); });
after(() => tmp.cleanup());

test('worker round trip equals the main-thread decode; errors keep code and path', async () => {
  const { json, expected } = randomSegment(77, tmp.dir, { maxRigs: 3 });
  const local = await createDecoder();
  const mine = local.decode(json);
  const worker = await createWorkerDecoder();
  try {
    assert.ok(['simd', 'scalar'].includes(worker.variant));
    const bytes = new TextEncoder().encode(json).buffer;
    const [fromString, fromBytes] = await Promise.all([worker.decode(json), worker.decode(bytes, { transfer: true })]);
    assert.equal(bytes.byteLength, 0, 'the transferred input buffer moved to the worker');
    for (const result of [fromString, fromBytes]) {
      assert.equal(result.rigs.length, expected.rigs.length);
      assert.equal(result.startFrame, mine.startFrame);
      result.rigs.forEach((rig, i) => {
        assert.equal(rig.id, mine.rigs[i].id);
        assert.equal(rig.frameCount, mine.rigs[i].frameCount);
        for (const field of ['loc', 'boneRot', 'boneOff', 'boneLen']) {
          assert.ok(rig[field] instanceof Float32Array);
          assert.equal(rig[field].buffer, result.buffer, 'all arrays view the transferred buffer');
          assert.equal(firstBitDifference(rig[field], mine.rigs[i][field]), -1, `rigs[${i}].${field}`);
          assert.equal(firstBitDifference(rig[field], expected.rigs[i][field]), -1, `rigs[${i}].${field} vs libzfp`);
        }
      });
    }
    await assert.rejects(worker.decode('{"version":"0.3.0","header":{}}'),
      (e) => e instanceof RigDecodeError && e.code === 'MISSING_KEY' && e.path.startsWith('header.'));
    const again = await worker.decode(json);
    assert.equal(again.rigs.length, expected.rigs.length, 'the worker still decodes after an error');
  } finally {
    await worker.terminate();
    mine.free();
    local.destroy();
  }
  await assert.rejects(worker.decode(json), /terminated/);
});

test('the worker entry speaks its protocol to a plain worker_threads Worker', async () => {
  const { json } = randomSegment(78, tmp.dir, { maxRigs: 1 });
  const worker = new Worker(new URL(import.meta.resolve('rigstream/worker')));
  const replies = [];
  const next = () => new Promise((resolve) => worker.once('message', resolve));
  worker.postMessage({ id: 1, op: 'decode', input: json });
  replies.push(await next());
  const module = new WebAssembly.Module(readFileSync(join(ROOT, 'dist/rigstream-scalar.wasm')));
  worker.postMessage({ id: 2, op: 'init', module, variant: 'scalar', options: {} });
  replies.push(await next());
  worker.postMessage({ id: 3, op: 'decode', input: json });
  replies.push(await next());
  worker.postMessage({ id: 4, op: 'bogus' });
  replies.push(await next());
  // A transferred input comes back once decoded when asked to (returnInput), and only then.
  const bytes = new TextEncoder().encode(json);
  const sent = bytes.slice().buffer;
  worker.postMessage({ id: 5, op: 'decode', input: sent, returnInput: true }, [sent]);
  const returned = await next();
  worker.postMessage({ id: 6, op: 'decode', input: bytes.slice() });
  const kept = await next();
  const bad = new TextEncoder().encode('{"version": 3}').buffer;
  worker.postMessage({ id: 7, op: 'decode', input: bad, returnInput: true }, [bad]);
  const refused = await next();
  await worker.terminate();
  assert.ok(!refused.ok && refused.input instanceof ArrayBuffer && refused.input.byteLength === 14, 'a refused input comes back too');
  assert.equal(sent.byteLength, 0, 'the input was transferred');
  assert.ok(returned.ok && returned.input instanceof ArrayBuffer, 'the input came back');
  assert.deepEqual(new Uint8Array(returned.input), bytes, 'unchanged');
  assert.ok(kept.ok && !('input' in kept), 'no input back unless asked');
  assert.equal(replies[0].ok, false, 'decode before init is refused');
  assert.deepEqual(replies[1], { id: 2, ok: true, result: { variant: 'scalar' } });
  assert.equal(replies[2].ok, true);
  const packed = replies[2].result;
  assert.ok(packed.buffer instanceof ArrayBuffer && packed.numbers instanceof Float64Array, 'a decode reply is packed (packed.js)');
  assert.equal(packed.strings[0], JSON.parse(json).version);
  assert.equal(replies[3].ok, false);
  assert.match(replies[3].error.message, /unknown op/);
});

test("the worker's reply straight from the C segment is what packing segment.toArrays() gives, and unpacks to it", async () => {
  const decoder = await createDecoder();
  try {
    for (const [seed, options] of [[86, undefined], [87, { fields: ['loc', 'boneLen'] }], [88, { fields: [] }], [89, { partial: true }]]) {
      const { json } = randomSegment(seed, tmp.dir, { maxRigs: 3 });
      const segment = decoder.decode(json, options);
      const arrays = segment.toArrays();
      segment.free();
      const packed = decodePacked(decoder, json, options);
      const { buffer: expectedBuffer, ...expected } = packSegmentArrays(arrays);
      const { buffer, ...got } = packed;
      assert.deepEqual(got, expected, `seed ${seed}: numbers, strings and errors`);
      assert.deepEqual(new Float32Array(buffer), new Float32Array(expectedBuffer).subarray(0, buffer.byteLength / 4), `seed ${seed}: values`);
      assert.deepEqual(unpackSegmentArrays(packed), arrays, `seed ${seed}: unpacked`);
    }
    assert.equal(decoder.liveSegments, 0, 'decodePacked() leaves no segment behind');
  } finally {
    decoder.destroy();
  }
});

test('a pool of 3 workers spreads decodes by pending bytes and returns what one decoder returns', async () => {
  const segments = [80, 81, 82, 83, 84, 85].map((seed) => randomSegment(seed, tmp.dir, { maxRigs: 2 }));
  const pool = await createWorkerDecoder({ workers: 3 });
  const local = await createDecoder();
  try {
    assert.equal(pool.size, 3);
    const results = segments.map(({ json }) => pool.decode(json));
    assert.equal(pool.pending, segments.length, 'every decode is pending until its worker replies');
    const decoded = await Promise.all(results);
    // Six inputs of one size in flight at once: the least-loaded choice gives each worker two.
    const same = segments[0].json;
    const spread = Array.from({ length: 6 }, () => pool.decode(same));
    assert.deepEqual(pool.pendingPerWorker, [2, 2, 2], 'equal inputs are spread evenly over the workers');
    await Promise.all(spread);
    assert.deepEqual(pool.pendingPerWorker, [0, 0, 0]);
    assert.equal(pool.pending, 0);
    decoded.forEach((result, k) => {
      const mine = local.decode(segments[k].json);
      try {
        assert.deepEqual(result.rigs.map((r) => r.id), mine.rigs.map((r) => r.id));
        result.rigs.forEach((rig, i) => {
          for (const field of ['loc', 'boneRot', 'boneOff', 'boneLen']) {
            assert.equal(firstBitDifference(rig[field], mine.rigs[i][field]), -1, `segment ${k} rigs[${i}].${field}`);
          }
        });
      } finally {
        mine.free();
      }
    });
  } finally {
    pool.terminate();
    local.destroy();
  }
});

test('pool options are checked; a worker that cannot start is a WORKER error saying what to do', async () => {
  for (const workers of [0, -1, 1.5, 65, 'two']) {
    await assert.rejects(createWorkerDecoder({ workers }), (e) => e instanceof RigDecodeError && e.code === 'INVALID_ARGUMENT', String(workers));
  }
  const missing = new URL('file:///nonexistent/worker.js');
  await assert.rejects(createWorkerDecoder({ workers: 2, workerUrl: missing }),
    (e) => e.code === 'WORKER' && e.message.includes(missing.href) && /workerUrl|createDecoder/.test(e.message));
});

test('pool results equal segment.toArrays() in every property: all fields, some fields and rigs, a partial decode', async () => {
  const { json } = randomSegment(86, tmp.dir, { maxRigs: 4 });
  const doc = JSON.parse(json);
  const broken = structuredClone(doc);
  broken.rigs[0].loc = '!!!!';
  const cases = [
    [json, {}],
    [json, { fields: ['loc', 'boneLen'], rigs: [doc.rigs[doc.rigs.length - 1].id] }],
    [JSON.stringify(broken), { partial: true }],
  ];
  const pool = await createWorkerDecoder({ workers: 1 });
  const local = await createDecoder();
  try {
    for (const [input, options] of cases) {
      const segment = local.decode(input, options);
      const want = segment.toArrays();
      segment.free();
      assert.deepStrictEqual(await pool.decode(input, options), want, JSON.stringify(options));
    }
    assert.equal((await pool.decode(cases[2][0], { partial: true })).errors.length, 1, 'the partial case has its error');
  } finally {
    pool.terminate();
    local.destroy();
  }
});

test('a malformed decode reply (a workerUrl that is not this rigstream/worker) rejects that decode, and only that one', async () => {
  const pool = await createWorkerDecoder({ workers: 1, workerUrl: new URL('./workers/malformed-reply.mjs', import.meta.url) });
  try {
    for (const kind of Object.keys(MALFORMED_KINDS)) {
      await assert.rejects(pool.decode(kind), (e) => e instanceof TypeError && /decode reply is malformed/.test(e.message) && /workerUrl/.test(e.message), kind);
    }
    const good = await pool.decode('a good one');
    assert.deepEqual([good.rigs.length, good.rigs[0].id, good.rigs[0].frameCount, good.rigs[0].fields, good.rigs[0].loc.length], [1, 'a', 1, ['loc'], 3]);
    assert.equal(pool.pending, 0);
  } finally {
    pool.terminate();
  }
});
