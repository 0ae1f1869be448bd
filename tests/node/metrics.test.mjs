// Motion metrics in WASM (decoder.createMetrics()) against the native CLI: segments written by
// `rigstream simulate` are fed one by one, and after each one the WASM report is byte for byte
// what `rigstream metrics` prints over the same first k segment files, in both module variants.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync, readdirSync } from 'node:fs';
import { join } from 'node:path';
import { Worker } from 'node:worker_threads';
import { createDecoder, RigDecodeError, SegmentFreedError } from 'rigstream';
import { runCli, tempDir } from './helpers.mjs';

let tmp;
let files;  // the simulated segment files, in frame order
before(() => {
  tmp = tempDir();
  const out = join(tmp.dir, 'sim');
  const made = runCli(['simulate', '--seed', '3', '--seconds', '6', '--segment', '1', '--out', out]);
  assert.equal(made.status, 0, made.stderr);
  files = readdirSync(out).filter((name) => name.startsWith('seg-')).sort().map((name) => join(out, name));
  assert.ok(files.length >= 6, `simulate wrote ${files.length} segments`);
});
after(() => tmp.cleanup());

function nativeMetrics(paths, extra = []) {
  const result = runCli(['metrics', ...extra, ...paths]);
  assert.equal(result.status, 0, result.stderr);
  return result.stdout;
}

for (const simd of [true, false]) {
  const variant = simd ? 'simd' : 'scalar';

  test(`${variant}: after every segment the WASM metrics equal the native CLI over the same prefix`, async () => {
    const decoder = await createDecoder({ simd });
    assert.equal(decoder.variant, variant);
    const metrics = decoder.createMetrics();
    for (let k = 0; k < files.length; k++) {
      const segment = decoder.decode(readFileSync(files[k]));
      metrics.add(segment);
      segment.free();  // the metrics keep no reference to the segment
      const prefix = files.slice(0, k + 1);
      const expected = nativeMetrics(prefix);
      assert.equal(metrics.json(), expected, `text after ${k + 1} segments`);
      assert.deepEqual(metrics.snapshot(), JSON.parse(expected), `object after ${k + 1} segments`);
      const heat = nativeMetrics(prefix, ['--heatmap', 'home-2']);
      assert.equal(metrics.json({ heatmap: 'home-2' }), heat);
      assert.deepEqual(metrics.snapshot({ heatmap: 'home-2' }), JSON.parse(heat));
    }
    // heatmap() is the snapshot's grid as numbers, without the report.
    const grid = metrics.heatmap('home-2');
    const inJson = metrics.snapshot({ heatmap: 'home-2' }).heatmap;
    assert.deepEqual([grid.cell, grid.min, grid.nx, grid.nz, grid.outsideSeconds], [inJson.cell, inJson.min, inJson.nx, inJson.nz, inJson.outsideSeconds]);
    assert.deepEqual([...grid.seconds], inJson.seconds.flat());
    assert.equal(metrics.heatmap('nobody'), null);
    assert.throws(() => metrics.heatmap(3), /rig id/);
    const last = metrics.snapshot({ heatmap: 'ball' });
    assert.equal(last.frames, files.length * 30);
    assert.ok(last.rigs.some((rig) => rig.type === 'ball' && 'nearest' in rig));
    assert.equal(last.heatmap?.rig, 'ball');
    metrics.reset();
    assert.deepEqual(metrics.snapshot().rigs, []);
    const heapWithMetrics = decoder.heapUsed();
    metrics.destroy();
    assert.ok(decoder.heapUsed() < heapWithMetrics, 'destroy() frees the C++ object');
    metrics.destroy();  // idempotent
    assert.equal(metrics.destroyed, true);
    assert.throws(() => metrics.snapshot(), SegmentFreedError);
    decoder.destroy();
  });

  test(`${variant}: options reach the C++ metrics (the same as the CLI's --smoothing and --cell)`, async () => {
    const decoder = await createDecoder({ simd });
    const metrics = decoder.createMetrics({ smoothingSeconds: 1.5, heatmapCell: 2 });
    for (const file of files.slice(0, 3)) {
      const segment = decoder.decode(readFileSync(file));
      metrics.add(segment);
      segment.free();
    }
    const expected = nativeMetrics(files.slice(0, 3), ['--smoothing', '1.5', '--cell', '2', '--heatmap', 'away-1']);
    assert.equal(metrics.json({ heatmap: 'away-1' }), expected);
    assert.throws(() => decoder.createMetrics({ nope: 1 }), (e) => e instanceof RigDecodeError && e.code === 'INVALID_ARGUMENT' && /unknown metrics option nope/.test(e.message));
    assert.throws(() => decoder.createMetrics({ jogSpeed: Number.NaN }), (e) => e instanceof RigDecodeError && e.code === 'INVALID_ARGUMENT');
    assert.throws(() => decoder.createMetrics({ jogSpeed: '2' }), /must be a number/);
    // Consistent as a whole is checked by the first add(), which then changes nothing.
    const inverted = decoder.createMetrics({ jogSpeed: 5, runSpeed: 4 });
    const segment = decoder.decode(readFileSync(files[0]));
    assert.throws(() => inverted.add(segment), (e) => e instanceof RigDecodeError && e.code === 'INVALID_ARGUMENT' && /band_edges/.test(e.message));
    assert.equal(inverted.snapshot().frames, 0);
    decoder.destroy();
    assert.equal(inverted.destroyed, true, 'the decoder destroys its metrics');
    assert.throws(() => inverted.add(segment), SegmentFreedError);
  });

  test(`${variant}: teams, ball type and heatmap bounds equal the CLI's --team, --ball-type, --heatmap-bounds`, async () => {
    const decoder = await createDecoder({ simd });
    const metrics = decoder.createMetrics({ teams: { 'home-2': 'subs', 'away-1': '' }, ballType: 'ball', heatmapBounds: [-20, -15, 20, 15] });
    for (const file of files.slice(0, 3)) {
      const segment = decoder.decode(readFileSync(file));
      metrics.add(segment);
      segment.free();
    }
    const expected = nativeMetrics(files.slice(0, 3), ['--team', 'home-2=subs', '--team', 'away-1=', '--ball-type', 'ball',
      '--heatmap-bounds', '-20,-15,20,15', '--heatmap', 'home-2']);
    assert.equal(metrics.json({ heatmap: 'home-2' }), expected);
    const snap = metrics.snapshot({ heatmap: 'home-2' });
    assert.ok(snap.teams.some((team) => team.id === 'subs'), 'the explicit team is listed');
    assert.equal(snap.rigs.find((rig) => rig.id === 'away-1').team, null, 'an empty team is no team');
    assert.deepEqual([snap.heatmap.min, snap.heatmap.nx, snap.heatmap.nz], [[-20, -15], 40, 30], 'fixed bounds are the grid');
    // The players as balls: the type decides, not the id.
    const asBalls = decoder.createMetrics({ ballType: 'humanoid' });
    const segment = decoder.decode(readFileSync(files[0]));
    asBalls.add(segment);
    assert.equal(asBalls.json(), nativeMetrics(files.slice(0, 1), ['--ball-type', 'humanoid']));
    assert.throws(() => decoder.createMetrics({ teams: 'home' }), /teams must be an object/);
    assert.throws(() => decoder.createMetrics({ teams: [['a', 1]] }), /\[rigId, team\] strings/);
    assert.throws(() => decoder.createMetrics({ ballType: '' }), (e) => e instanceof RigDecodeError && e.code === 'INVALID_ARGUMENT');
    assert.throws(() => decoder.createMetrics({ heatmapBounds: [0, 0, 1] }), /heatmapBounds must be/);
    assert.throws(() => decoder.createMetrics({ heatmapBounds: [0, 0, Infinity, 1] }), (e) => e instanceof RigDecodeError && /finite/.test(e.message));
    decoder.destroy();
  });

  test(`${variant}: figures() gives the snapshot's numbers without JSON`, async () => {
    const decoder = await createDecoder({ simd });
    const metrics = decoder.createMetrics();
    assert.deepEqual(metrics.figures(), { rigs: [], teams: [] });
    for (const file of files.slice(0, 3)) {
      const segment = decoder.decode(readFileSync(file));
      metrics.add(segment);
      segment.free();
      const { rigs, teams } = metrics.figures();
      const snap = metrics.snapshot();
      assert.equal(rigs.length, snap.rigs.length);
      snap.rigs.forEach((r, i) => {
        const f = rigs[i];
        assert.deepEqual([f.id, f.team, f.type], [r.id, r.team, r.type]);
        assert.deepEqual([f.distance, f.speed, f.topSpeed, f.sprints, f.walk, f.jog, f.run, f.sprint, f.accelerations, f.decelerations, f.seconds, f.glitches, f.lastFrame],
          [r.distance, r.speed, r.topSpeed, r.sprints, r.bands.walk, r.bands.jog, r.bands.run, r.bands.sprint, r.accelerations, r.decelerations, r.seconds, r.glitches, r.lastFrame], r.id);
        if (r.type === 'ball') assert.equal(rigs[f.nearestRig]?.id ?? null, r.nearest);
        else assert.equal(f.possessionSeconds, r.possessionSeconds);
      });
      assert.deepEqual(teams.map((t) => [t.id, t.players, t.centroidX, t.centroidZ, t.width, t.depth, t.meanDistance, t.averageWidth]),
        snap.teams.map((t) => [t.id, t.players, t.centroid[0], t.centroid[1], t.width, t.depth, t.meanDistance, t.average.width]));
    }
    metrics.reset();
    assert.deepEqual(metrics.figures(), { rigs: [], teams: [] });
    decoder.destroy();
  });

  test(`${variant}: speedTrace() gives the speed at every frame, the last equal to the JSON's`, async () => {
    const decoder = await createDecoder({ simd });
    const metrics = decoder.createMetrics();
    assert.equal(metrics.speedTrace('home-2'), null, 'nothing fed yet');
    for (const file of files.slice(0, 2)) {
      const segment = decoder.decode(readFileSync(file));
      metrics.add(segment);
      segment.free();
    }
    const trace = metrics.speedTrace('home-2');
    assert.equal(trace.firstFrame, 30);
    assert.equal(trace.speeds.length, 30);
    const rig = metrics.snapshot().rigs.find((r) => r.id === 'home-2');
    assert.equal(trace.speeds[29], rig.speed);
    assert.ok(trace.speeds.every((v) => v >= 0 && v < 12), 'plausible speeds');
    assert.equal(metrics.speedTrace('nobody'), null);
    assert.throws(() => metrics.speedTrace(7), /rig id/);
    decoder.destroy();
  });

  test(`${variant}: out of order, freed, foreign and non-segments give clear errors and change nothing`, async () => {
    const decoder = await createDecoder({ simd });
    const other = await createDecoder({ simd });
    const metrics = decoder.createMetrics();
    const first = decoder.decode(readFileSync(files[0]));
    const second = decoder.decode(readFileSync(files[1]));
    metrics.add(second);
    const before = metrics.json();
    assert.throws(() => metrics.add(first), (e) => e instanceof RigDecodeError && e.code === 'BAD_FRAME_RANGE' && /already fed/.test(e.message));
    assert.throws(() => metrics.add(second), (e) => e instanceof RigDecodeError && e.code === 'BAD_FRAME_RANGE');
    const third = decoder.decode(readFileSync(files[2]));
    third.free();
    assert.throws(() => metrics.add(third), SegmentFreedError);
    const foreign = other.decode(readFileSync(files[2]));
    assert.throws(() => metrics.add(foreign), (e) => e instanceof RigDecodeError && e.code === 'INVALID_ARGUMENT' && /another decoder/.test(e.message));
    // @ts-ignore deliberately not a Segment
    assert.throws(() => metrics.add(foreign.toArrays()), /takes a Segment/);
    assert.throws(() => metrics.snapshot({ heatmap: 'nobody' }), (e) => e instanceof RigDecodeError && e.code === 'BAD_VALUE' && e.path === 'heatmap');
    assert.equal(metrics.json(), before, 'no error changed the figures');
    if (typeof Symbol.dispose === 'symbol') {
      metrics[Symbol.dispose]();
      assert.equal(metrics.destroyed, true);
    }
    other.destroy();
    decoder.destroy();
    assert.throws(() => decoder.createMetrics(), SegmentFreedError);
  });
}

test('metrics run in a worker thread too: figures posted back equal the CLI over the same segments', async () => {
  const worker = new Worker(new URL('./workers/metrics-thread.mjs', import.meta.url), { workerData: { simd: true, options: { smoothingSeconds: 1 } } });
  const reply = () => new Promise((resolve, reject) => { worker.once('message', resolve); worker.once('error', reject); });
  try {
    worker.postMessage(files.slice(0, 2));
    let got = await reply();
    assert.equal(got.json, nativeMetrics(files.slice(0, 2), ['--smoothing', '1']));
    worker.postMessage(files.slice(2, 4));   // incremental across messages
    got = await reply();
    const text = nativeMetrics(files.slice(0, 4), ['--smoothing', '1']);
    assert.equal(got.json, text);
    const expected = JSON.parse(text);
    assert.deepEqual(got.figures.rigs.map((r) => [r.id, r.distance, r.topSpeed]), expected.rigs.map((r) => [r.id, r.distance, r.topSpeed]));
    worker.postMessage(null);
  } finally {
    await worker.terminate();
  }
});
