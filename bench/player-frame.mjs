// Benchmark (not a test): main-thread milliseconds per frame of the three.js player with many
// rigs. For each player count (default 22, 500, 1000: 23, 501, 1001 rigs with the ball) it writes a simulated recording with this
// repository's CLI (`rigstream simulate --players N`), serves it with each checkout's own server
// (web/server/main.mjs --no-live) and plays it in Debian's headless Chromium (SwiftShader WebGL)
// in a scene like the viewer's (hemisphere + shadowed directional light, ground), with every
// segment decoded before the clock starts. Per frame it times
//   update: player.update(1/30)   (sampling, pose maths, bone matrices)
//   render: renderer.render()     (three.js CPU work and WebGL calls, shadow pass included)
// then waits for the GPU outside the timed region (readPixels of one pixel), on a 64x64 canvas:
// the software rasteriser's work is excluded (it runs in Chromium's GPU process; draining it
// after each frame keeps a backlog from stalling the next frame's calls). Each variant has a
// browser of its own, so one variant's GPU work never queues in front of the other's.
// Variants are alternated round by round in one run: "after" (this repository) and, with
// --before DIR, another checkout (e.g. an export of main with this repository's dist/).
// Also counts draw calls (renderer.info.render.calls) and, for this repository, the bytes the
// JavaScript heap grows by over 100 update() calls without rendering (allocation sampling).
//
// Usage: node bench/player-frame.mjs [--before DIR] [--players 22,500,1000] [--rounds N]
//          [--frames N] [--cli PATH] [--json FILE]
//   --before  a checkout with dist/ built and node_modules/three (as bench/viewer-load.mjs --root)
//   --players comma-separated player counts (default 22,500,1000; the simulator takes 1..1000)
//   --rounds  alternated timed windows per variant and count (default 3; means over all frames)
//   --frames  frames per window (default: 6000 / players, between 20 and 200)
//   --cli     the rigstream binary (default build/rigstream)
// Results and how they were made: bench/README.md, "The three.js player with many rigs".
import { execFileSync } from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { CHROMIUM_ARGS, describeCheckout, startServerProcess, stopOnDeadlineOrSignal } from '../tests/browser/support.mjs';  // the browser tests' flags (SwiftShader)

const here = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..');
const args = process.argv.slice(2);
const KNOWN = new Set(['--before', '--players', '--rounds', '--frames', '--cli', '--json']);
for (let i = 0; i < args.length; i += 2) if (!KNOWN.has(args[i]) || i + 1 >= args.length) usage(`bad option ${args[i]}`);
function option(name, fallback) {
  const i = args.indexOf(name);
  return i < 0 ? fallback : args[i + 1];
}
function usage(message) {
  process.stderr.write(`player-frame: ${message}\nusage: node bench/player-frame.mjs [--before DIR] [--players 22,500,1000] [--rounds N] [--frames N] [--cli PATH] [--json FILE]\n`);
  process.exit(2);
}
const before = option('--before', null);
const counts = option('--players', '22,500,1000').split(',').map(Number);
const ROUNDS = Number(option('--rounds', '3'));
const framesOption = option('--frames', null);
const cli = path.resolve(option('--cli', path.join(here, 'build', 'rigstream')));
const jsonOut = option('--json', null);
if (!counts.every((n) => Number.isInteger(n) && n >= 1 && n <= 1000)) usage('--players: counts 1..1000');
if (!Number.isInteger(ROUNDS) || ROUNDS < 1 || ROUNDS > 20) usage('--rounds must be 1..20');
const SECONDS = 3;            // of simulated play per source: looped while measuring
const TOTAL_SECONDS = 1500;   // the whole run is bounded
const CHROMIUM = process.env.RIGSTREAM_CHROMIUM || '/usr/bin/chromium';

const variants = [{ name: 'after', root: here }];
if (before) variants.unshift({ name: 'before', root: path.resolve(before) });
for (const v of variants) {
  for (const need of ['web/server/main.mjs', 'dist/index.js', 'node_modules/three/build/three.module.js']) {
    if (!fs.existsSync(path.join(v.root, need))) { process.stderr.write(`player-frame: ${path.join(v.root, need)} not found\n`); process.exit(1); }
  }
}
if (!fs.existsSync(cli)) { process.stderr.write(`player-frame: ${cli} not found: bash tools/native-build.sh build\n`); process.exit(1); }

// --- what was started, and stopping it
const servers = [];
const browsers = [];
const data = fs.mkdtempSync(path.join(os.tmpdir(), 'rigstream-player-frame-'));
async function stopAll() {
  for (const b of browsers.splice(0)) await Promise.race([b.close().catch(() => {}), new Promise((r) => setTimeout(r, 10000))]);
  for (const s of servers.splice(0)) await s.stop();
  fs.rmSync(data, { recursive: true, force: true });
}
const deadline = stopOnDeadlineOrSignal('player-frame', TOTAL_SECONDS, stopAll);

async function startServer(root) {
  const server = await startServerProcess(['--data', data], { checkout: root, cliPath: cli, timeoutMs: 20000 });
  servers.push(server);
  return server.base;
}

// A simulated recording of `players` players: the folder under the servers' /examples/data/.
function simulate(players) {
  const name = `p${players}`;
  execFileSync(cli, ['simulate', '--players', String(players), '--seconds', String(SECONDS), '--out', path.join(data, name)],
    { stdio: ['ignore', 'ignore', 'inherit'] });
  return `/examples/data/${name}/manifest.json`;
}

// In the page: a scene like the viewer's, a player on `src` with every segment decoded.
async function openScene(page, src, maxRigs) {
  return page.evaluate(async ({ src, maxRigs }) => {
    const THREE = await import('/node_modules/three/build/three.module.js');
    const { RigPlayer } = await import('/web/three/index.js');
    const canvas = document.createElement('canvas');
    document.body.appendChild(canvas);
    const renderer = new THREE.WebGLRenderer({ canvas, antialias: false });
    renderer.setPixelRatio(1);
    renderer.setSize(64, 64, false);
    renderer.shadowMap.enabled = true;
    renderer.shadowMap.type = THREE.PCFShadowMap;
    const scene = new THREE.Scene();
    const camera = new THREE.PerspectiveCamera(45, 1, 0.05, 500);
    camera.position.set(4, 9, 18);
    camera.lookAt(0, 0.8, 0);
    scene.add(new THREE.HemisphereLight(0xdfefff, 0x4a5a3a, 1.4));
    const sun = new THREE.DirectionalLight(0xffffff, 2.2);
    sun.position.set(20, 40, 15);
    sun.castShadow = true;
    sun.shadow.mapSize.set(1024, 1024);
    scene.add(sun, sun.target);
    const ground = new THREE.Mesh(new THREE.PlaneGeometry(400, 400), new THREE.MeshStandardMaterial({ color: 0x4f7a43 }));
    ground.rotation.x = -Math.PI / 2;
    ground.receiveShadow = true;
    scene.add(ground);
    const player = new RigPlayer({ parent: scene, maxRigs, loop: true, timeline: { maxCachedSegments: 16 } });
    await player.load(src);
    for (let f = player.startFrame; f <= player.endFrame; f += 15) await player.seek(f);  // decode everything
    await player.seek(player.startFrame);
    player.play();
    const gl = renderer.getContext();
    const pixel = new Uint8Array(4);
    window.benchFrames = (frames) => {
      const update = [], render = [];
      let calls = 0, triangles = 0;
      for (let i = 0; i < frames; i++) {
        const t0 = performance.now();
        player.update(1 / 30);
        const t1 = performance.now();
        renderer.render(scene, camera);
        const t2 = performance.now();
        calls = renderer.info.render.calls;
        triangles = renderer.info.render.triangles;
        gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, pixel);  // waits for the rasteriser: not timed
        update.push(t1 - t0);
        render.push(t2 - t1);
      }
      return { update, render, calls, triangles, rigs: player.presentRigs().length, stalled: player.stalled };
    };
    window.benchUpdateOnly = (frames) => { for (let i = 0; i < frames; i++) player.update(1 / 30); };
    window.benchFrames(5);  // compile shaders, first uploads
    return { rigs: player.presentRigs().length, frames: player.endFrame - player.startFrame + 1 };
  }, { src, maxRigs });
}

// Bytes allocated by `frames` player.update() calls, from the sampling heap profiler (objects of
// every size are sampled about once per 64 bytes; what the profile attributes to any function),
// after 500 calls more of warm-up.
async function allocatedBytes(page, frames) {
  const cdp = await page.context().newCDPSession(page);
  await cdp.send('HeapProfiler.enable');
  await page.evaluate((n) => window.benchUpdateOnly(n), 500);  // optimised code: V8's interpreter boxes numbers
  await cdp.send('HeapProfiler.collectGarbage');
  await cdp.send('HeapProfiler.startSampling', { samplingInterval: 64, includeObjectsCollectedByMajorGC: true, includeObjectsCollectedByMinorGC: true });
  await page.evaluate((n) => window.benchUpdateOnly(n), frames);
  const { profile } = await cdp.send('HeapProfiler.stopSampling');
  await cdp.detach();
  const byFunction = new Map();
  // Only JavaScript of the served files counts: not V8's own nodes ("(IDLE_EXTERNAL)", ...) nor
  // the bench's loop (evaluated code has no URL).
  const walk = (node) => {
    const { functionName, url, lineNumber } = node.callFrame;
    const name = `${functionName || '(anonymous)'} ${url.replace(/^.*\/(web|node_modules|dist)\//, '$1/')}:${lineNumber + 1}`;
    if (node.selfSize && url) byFunction.set(name, (byFunction.get(name) ?? 0) + node.selfSize);
    for (const child of node.children) walk(child);
  };
  walk(profile.head);
  const total = [...byFunction.values()].reduce((a, b) => a + b, 0);
  const top = [...byFunction].sort((a, b) => b[1] - a[1]).slice(0, 5);
  return { total, perFrame: total / frames, top };
}

// Means: the page's clock ticks in 0.1 ms (with jitter), so one frame's time is coarse but the
// mean of many is not.
function mean(list) {
  return list.reduce((a, b) => a + b, 0) / list.length;
}
function quantile(list, q) {
  const s = [...list].sort((a, b) => a - b);
  return s[Math.min(s.length - 1, Math.floor(q * s.length))];
}
const fmt = (x, digits = 2) => x.toFixed(digits);

async function main() {
  const { chromium } = await import(path.join(here, 'node_modules', 'playwright-core', 'index.mjs'));
  for (const v of variants) {
    v.base = await startServer(v.root);
    v.checkout = describeCheckout(v.root);
    v.browser = await chromium.launch({ executablePath: CHROMIUM, args: CHROMIUM_ARGS, headless: true });
    browsers.push(v.browser);
  }
  const rows = [];
  for (const players of counts) {
    const src = simulate(players);
    const frames = framesOption ? Number(framesOption) : Math.max(20, Math.min(200, Math.round(6000 / players)));
    const pages = [];
    for (const v of variants) {
      const page = await v.browser.newPage();
      const problems = [];
      page.on('pageerror', (e) => problems.push(e.message));
      // HTTP errors are reported by URL (the browser's own favicon request aside)
      page.on('console', (m) => { if (m.type() === 'error' && !/^Failed to load resource/.test(m.text())) problems.push(m.text()); });
      page.on('response', (r) => { if (r.status() >= 400 && !r.url().endsWith('/favicon.ico')) problems.push(`HTTP ${r.status()} ${r.url()}`); });
      await page.goto(`${v.base}/sources.json`);  // an origin to import from, no page script running
      const info = await openScene(page, src, Math.max(512, players + 16));
      pages.push({ v, page, info, problems, update: [], render: [], calls: 0, triangles: 0, rigs: 0 });
    }
    for (let round = 0; round < ROUNDS; round++) {
      for (const p of pages) {
        const r = await p.page.evaluate((n) => window.benchFrames(n), frames);
        p.update.push(...r.update);
        p.render.push(...r.render);
        Object.assign(p, { calls: r.calls, triangles: r.triangles, rigs: r.rigs });
      }
    }
    for (const p of pages) {
      const alloc = p.v.name === 'after' ? await allocatedBytes(p.page, 100) : null;
      if (p.problems.length) throw new Error(`${p.v.name}, ${players} players: page problems:\n${p.problems.join('\n')}`);
      const totals = p.update.map((u, i) => u + p.render[i]);
      rows.push({ players, variant: p.v.name, checkout: p.v.checkout, rigs: p.rigs, frames: p.update.length,
        update: mean(p.update), render: mean(p.render), total: mean(totals), p90: quantile(totals, 0.9),
        calls: p.calls, triangles: p.triangles, alloc, samples: { update: p.update, render: p.render } });
      await p.page.close();
    }
  }
  const lines = [];
  lines.push('| players | variant | rigs drawn | frames | update ms | render ms (CPU) | update + render ms | p90 | draw calls | triangles | update allocation, bytes/frame |');
  lines.push('| ---: | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |');
  for (const r of rows) {
    lines.push(`| ${r.players} | ${r.variant} (${r.checkout}) | ${r.rigs} | ${r.frames} | ${fmt(r.update)} | ${fmt(r.render)} | **${fmt(r.total)}** | ${fmt(r.p90, 1)} | ${r.calls} | ${r.triangles} | ${r.alloc ? fmt(r.alloc.perFrame, 0) : ''} |`);
  }
  process.stdout.write(`${lines.join('\n')}\n\nmeans over every frame of ${ROUNDS} alternated rounds (p90: of update + render); rigs drawn include the ball\n`);
  for (const r of rows) if (r.alloc && r.alloc.top.length) process.stdout.write(`\n${r.players} players, largest allocation sites in update(): ${r.alloc.top.map(([n, b]) => `${n} ${b} B`).join('; ')}\n`);
  if (jsonOut) fs.writeFileSync(jsonOut, JSON.stringify(rows, null, 2));
}

main().then(async () => { clearTimeout(deadline); await stopAll(); }, async (err) => {
  process.stderr.write(`player-frame: ${err.stack || err}\n`);
  clearTimeout(deadline);
  await stopAll();
  process.exit(1);
});
