// A producer that writes a folder (docs/manifest.md, "Producers that write a folder"): one file
// per segment, seg_<startFrame>.json, sorted keys, fps 30.0, base64 ending in NUL and a window
// with "rigs": null (both when the decoders accept them), written into the folder during the test
// at one file per second, two of them slowly (one pausing half-way, long enough for its size and
// time to look stable). The real server (`web/server/main.mjs --dir`, which runs
// `rigstream manifest --watch`) must let the viewer play it LIVE, following new files, never
// serving a file before it is complete (the access log's times and the bytes the browser got),
// and, once the writer stops and the server ends the manifest, play to the end and stop.
// Cross-check: the poses at the same frames are equal (1e-6 m) live while being written, from
// the ended folder, from the folder played recorded through a folder URL (a manifest the server
// makes), and from all of it concatenated into one segment (`rigstream encode --mode reversible`).
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import { spawnSync } from 'node:child_process';
import {
  cli, tempDir, launchBrowser, openViewer, stateAt, maxDistance, producerJson, requireManifestCli, decodersAccept,
  concatDumps, dumpSegment, encodeSegment, startServerProcess,
} from './support.mjs';

const WINDOWS = 10;          // 1 s segments
const PREWRITTEN = 2;        // in the folder before the server starts
const SLOW = new Map([[4, 'steady'], [7, 'pause']]);   // windows written slowly, and how
const END_AFTER = 5;         // --dir-end-after (s): longer than any pause of the writer
const FRAMES = [10, 31, 59.5, 75, 120, 150.25, 200, 239, 250, 299];
let srv, browser, data, folder, staged, completedAt, features;

const sleep = (ms) => new Promise((resolve) => setTimeout(resolve, ms));
const nameOf = (w) => `seg_${w * 30}.json`;

// The producer's bytes of window `w`: the simulator's segment rewritten producer-style.
function producerBytes(w) {
  const json = JSON.parse(fs.readFileSync(staged[w], 'utf8'));
  if (w === 0 && features.nullRigs) json.rigs = null;   // no rig tracked yet in the first window
  return Buffer.from(producerJson(json, { nul: features.nul }));
}

// Writes window `w` under its final name, as a producer does (no rename): at once, in small
// chunks over 1.5 s, or half, a pause longer than the watcher's stability check, then the rest.
async function writeWindow(w, how = 'fast') {
  const bytes = producerBytes(w);
  const file = path.join(folder, nameOf(w));
  const fd = fs.openSync(file, 'w');
  try {
    if (how === 'fast') fs.writeSync(fd, bytes);
    else {
      const half = how === 'pause' ? Math.floor(bytes.length / 2) : 0;
      if (half) { fs.writeSync(fd, bytes, 0, half); await sleep(700); }
      const chunks = how === 'pause' ? 30 : 60;
      const step = Math.ceil((bytes.length - half) / chunks);
      for (let at = half; at < bytes.length; at += step) {
        fs.writeSync(fd, bytes, at, Math.min(step, bytes.length - at));
        await sleep(how === 'pause' ? 27 : 25);
      }
    }
  } finally {
    fs.closeSync(fd);
  }
  completedAt.set(nameOf(w), Date.now());
}

before(async () => {
  requireManifestCli();
  data = tempDir('rigstream-producer-');
  folder = path.join(data, 'producer');
  const stage = path.join(data, 'stage');
  fs.mkdirSync(folder);
  const sim = spawnSync(cli, ['simulate', '--out', stage, '--seconds', String(WINDOWS), '--segment', '1', '--players', '4', '--seed', '7'], { encoding: 'utf8' });
  assert.equal(sim.status, 0, sim.stderr);
  staged = fs.readdirSync(stage).filter((f) => /^seg-\d+\.json$/.test(f)).sort().map((f) => path.join(stage, f));
  assert.equal(staged.length, WINDOWS);
  // The decoders learn NUL-terminated base64 and "rigs": null; use them once both accept them.
  const probe = JSON.parse(fs.readFileSync(staged[1], 'utf8'));
  features = {
    nul: await decodersAccept(producerJson(probe, { nul: true }), data),
    nullRigs: await decodersAccept(producerJson({ ...probe, rigs: null }), data),
  };
  console.log(`# producer files: base64 with NUL ${features.nul ? 'yes' : 'NO (decoder does not accept it yet)'}, "rigs": null ${features.nullRigs ? 'yes' : 'NO (decoder does not accept it yet)'}`);
  browser = await launchBrowser();
  // The producer is running: the viewer opens within END_AFTER s of its last file.
  completedAt = new Map();
  for (let w = 0; w < PREWRITTEN; w++) await writeWindow(w);
  srv = await startServerProcess(['--data', data, '--dir', folder, '--dir-end-after', String(END_AFTER), '--dir-poll-ms', '200', '--log']);
});

after(async () => {
  await browser?.close();
  const exit = await srv?.stop();
  if (exit) assert.equal(exit.code, 0, `server exit ${JSON.stringify(exit)}`);
});

function sortRigs(state) {
  return state.rigs.map((r) => ({ id: r.id, joints: r.joints })).sort((a, b) => (a.id < b.id ? -1 : 1));
}

function assertSamePoses(a, b, what) {
  for (const f of Object.keys(a)) {
    if (!(f in b)) continue;
    const ra = a[f], rb = b[f];
    assert.deepEqual(ra.map((r) => r.id), rb.map((r) => r.id), `${what}: rigs at frame ${f}`);
    for (let i = 0; i < ra.length; i++) {
      const d = maxDistance(ra[i].joints, rb[i].joints);
      assert.ok(d <= 1e-6, `${what}: rig ${ra[i].id} at frame ${f} differs by ${d} m`);
    }
  }
}

async function posesOf(page, frames) {
  const out = {};
  for (const f of frames) out[f] = sortRigs(await stateAt(page, f));
  return out;
}

test('a folder written during the test plays live, never a half-written file, then ends', async () => {
  const page = await browser.newPage({ viewport: { width: 640, height: 400 } });
  const bodies = [];
  page.on('response', (r) => {
    if (/\/dir\/seg_\d+\.json$/.test(new URL(r.url()).pathname) && r.status() === 200) bodies.push(r.body().then((b) => ({ url: r.url(), b }), () => null));
  });
  page.problems = [];
  page.on('pageerror', (err) => page.problems.push(`pageerror: ${err.message}`));
  await page.goto(`${srv.base}/?shadows=0`);   // "/" redirects to the folder
  await page.waitForFunction(() => window.rigstreamViewer && window.rigstreamViewer.ready, null, { timeout: 30000 });
  await page.evaluate(() => window.rigstreamViewer.ready);
  assert.equal(new URL(page.url()).searchParams.get('src'), '/dir/manifest.json');

  let writing = true;
  const writer = (async () => {
    let next = Date.now();
    for (let w = PREWRITTEN; w < WINDOWS; w++) {
      await sleep(Math.max(0, next - Date.now()));
      next += 1000;
      await writeWindow(w, SLOW.get(w));
    }
  })().finally(() => { writing = false; });

  const samples = [];
  let live = null;
  while (writing) {
    await page.waitForTimeout(250);
    const s = await page.evaluate(() => ({ ...window.rigstreamViewer.live(), frame: window.rigstreamViewer.state().frame,
      rigs: window.rigstreamViewer.state().rigs.length, badge: !document.getElementById('live').hidden }));
    samples.push(s);
    // Half-way through the writing, the poses at frames already written (and listed).
    if (!live && s.edge >= 5 * 30 - 1) {
      const written = FRAMES.filter((f) => Math.ceil(f) <= s.edge);
      live = { edge: s.edge, poses: await posesOf(page, written) };
      s.seeked = true;
      await page.evaluate(() => window.rigstreamViewer.play());
    }
  }
  await writer;
  assert.ok(live, 'the live edge reached window 5 while the folder was written');
  assert.ok(Object.keys(live.poses).length >= 5, `poses taken live at ${Object.keys(live.poses)}`);
  assert.ok(samples.every((s) => s.live && s.badge), 'live mode with the LIVE badge while written');
  const first = samples[0], last = samples[samples.length - 1];
  assert.ok(last.edge >= first.edge + 4 * 30, `the live edge followed new files: ${first.edge} -> ${last.edge}`);
  assert.ok(samples.every((s) => s.frame <= s.edge), 'never past the live edge');
  for (let i = 1; i < samples.length; i++) if (samples[i].frame < samples[i - 1].frame) assert.ok(samples[i - 1].seeked, 'the playhead goes back only when the test seeks');
  assert.ok(samples.slice(4).some((s) => s.rigs > 0), 'rigs shown while live');

  // The writer has stopped: after END_AFTER s the server ends the manifest; the player plays to
  // the end of the stream and stops there (no loop).
  await page.waitForFunction(() => !window.rigstreamViewer.live().live, null, { timeout: 30000 });
  await page.waitForFunction((end) => { const s = window.rigstreamViewer.state(); return s.frame >= end && !s.playing; }, WINDOWS * 30 - 1, { timeout: 40000 });

  // No file was fetched before it was complete: by the server's own log times, and by content.
  const gets = srv.stderr.map((l) => /^(\S+) GET \/dir\/(seg_\d+\.json)/.exec(l.line)).filter(Boolean);
  assert.ok(new Set(gets.map((g) => g[2])).size >= WINDOWS - PREWRITTEN, `segments fetched: ${gets.length}`);
  for (const [, at, name] of gets) {
    assert.ok(completedAt.has(name) && Date.parse(at) >= completedAt.get(name), `${name} requested at ${at}, before it was complete`);
  }
  const got = (await Promise.all(bodies)).filter(Boolean);
  assert.ok(got.length >= WINDOWS - PREWRITTEN);
  for (const { url, b } of got) assert.ok(b.equals(fs.readFileSync(path.join(folder, path.basename(new URL(url).pathname)))), `${url}: bytes differ from the final file`);

  await page.waitForFunction(() => document.getElementById('live').hidden, null, { timeout: 15000 });   // the badge is redrawn every few frames
  const ended = await page.evaluate(() => window.rigstreamViewer.state());
  assert.equal(ended.frame, WINDOWS * 30 - 1);
  assert.deepEqual(await page.evaluate(() => window.rigstreamViewer.errors()), []);
  assert.deepEqual(page.problems, []);
  assert.ok(srv.stderr.some((l) => /ending its manifest/.test(l.line)), 'the server said it ended the manifest');
  // The half written before the pause held still long enough to be tried, and did not decode.
  assert.ok(srv.stderr.some((l) => new RegExp(`${nameOf(7)}.*not listed`).test(l.line)), `the watcher tried ${nameOf(7)} half-written and left it out`);
  await page.close();

  // The same data three more ways, at the same frames.
  const ended2 = await openViewer(browser, srv.base, '/dir/manifest.json', 'autoplay=0&shadows=0', { width: 640, height: 400 });
  const recorded = await posesOf(ended2, FRAMES);
  await ended2.close();
  assert.equal(recorded[10].length, features.nullRigs ? 0 : 5, 'rigs in the first window');
  assert.equal(recorded[120].length, 5, '4 players and the ball');
  assertSamePoses(live.poses, recorded, 'live while written vs ended folder');

  const copy = path.join(data, 'copy');
  fs.mkdirSync(copy);
  for (let w = 0; w < WINDOWS; w++) fs.copyFileSync(path.join(folder, nameOf(w)), path.join(copy, nameOf(w)));
  const viaFolderUrl = await openViewer(browser, srv.base, '/examples/data/copy/', 'autoplay=0&shadows=0', { width: 640, height: 400 });
  assertSamePoses(recorded, await posesOf(viaFolderUrl, FRAMES), 'folder URL (server-made manifest) vs ended folder');
  await viaFolderUrl.close();

  const dumps = staged.map((f) => dumpSegment(f));
  if (features.nullRigs) dumps[0].rigs = [];
  encodeSegment(concatDumps(dumps), path.join(data, 'one.json'), ['--mode', 'reversible']);
  const one = await openViewer(browser, srv.base, '/examples/data/one.json', 'autoplay=0&shadows=0', { width: 640, height: 400 });
  assertSamePoses(recorded, await posesOf(one, FRAMES), 'one concatenated segment vs ended folder');
  await one.close();

  // The motion metrics agree as well: the producer's folder, its live-made manifest and the one
  // big segment give the same figures (rigstream metrics reads folders like rigstream manifest).
  const metricsOf = (p) => {
    const r = spawnSync(cli, ['metrics', p], { encoding: 'utf8', maxBuffer: 1 << 26 });
    assert.equal(r.status, 0, `rigstream metrics ${p}: ${r.stderr}`);
    return JSON.parse(r.stdout);
  };
  const fromFolder = metricsOf(folder);
  assert.ok(fromFolder.rigs.length === 5 && fromFolder.rigs.some((rig) => rig.distance > 1), 'metrics of 4 players and the ball');
  assert.deepEqual(metricsOf(path.join(folder, 'manifest.json')), fromFolder, 'metrics: live-made manifest vs folder');
  assert.deepEqual(metricsOf(path.join(data, 'one.json')), fromFolder, 'metrics: one concatenated segment vs folder');
});
