// A rigstream starting point: decode a segment on the main thread and in a worker pool, play a
// segment stream with the three.js player, and show the same stream in the 2D dashboard. The page reports what it found in #status (and in
// window.exampleResult, which tests/examples/run.mjs reads).
import * as THREE from 'three';
import { createDecoder, createWorkerDecoder } from 'rigstream';
import { RigPlayer } from 'rigstream/three';
import { RigDashboard } from 'rigstream/dashboard';
import 'rigstream/dashboard.css';
import 'uplot/dist/uPlot.min.css';

const SEGMENT_URL = 'data/segment.json';    // one segment (rigstream simulate writes seg-*.json)
const MANIFEST_URL = 'data/manifest.json';  // a stream of segments

const statusLines = [];
function report(line) {
  statusLines.push(line);
  document.querySelector('#status').textContent = statusLines.join('\n');
}

async function fetchBytes(url) {
  const response = await fetch(url);
  if (!response.ok) throw new Error(`${url}: HTTP ${response.status}`);
  return new Uint8Array(await response.arrayBuffer());
}

// A few numbers that identify a decoded rig: enough to compare two decoders.
function rigSummary(rig) {
  return {
    id: rig.id, type: rig.type, name: rig.name, startFrame: rig.startFrame, endFrame: rig.endFrame,
    frameCount: rig.frameCount, numRot: rig.numRot, numOff: rig.numOff, numLen: rig.numLen,
    loc: Array.from(rig.loc.subarray(0, 3)),
    boneRot: Array.from(rig.boneRot.subarray(0, 4)),
    locSum: rig.loc.reduce((sum, value) => sum + value, 0),
  };
}

// Works for a Segment (views of WASM memory) and for the worker's plain copy alike.
function segmentSummary(segment) {
  return {
    version: segment.version, startFrame: segment.startFrame, endFrame: segment.endFrame, fps: segment.fps,
    rigCount: segment.rigs.length, rigs: segment.rigs.map(rigSummary),
  };
}

async function decodeOnMainThread(bytes) {
  const decoder = await createDecoder();
  const segment = decoder.decode(bytes);
  try {
    return { variant: decoder.variant, ...segmentSummary(segment) };
  } finally {
    segment.free();  // the views die with the segment: summarise first
    decoder.destroy();
  }
}

async function decodeInWorkers(bytes) {
  const pool = await createWorkerDecoder({ workers: 2 });
  try {
    const copy = await pool.decode(bytes);  // a plain copy: no WASM memory involved
    return { keys: Object.keys(copy).sort(), rigKeys: Object.keys(copy.rigs[0]).sort(), ...segmentSummary(copy) };
  } finally {
    pool.terminate();
  }
}

function createScene() {
  const renderer = new THREE.WebGLRenderer({ antialias: true });
  renderer.setPixelRatio(window.devicePixelRatio);
  renderer.setSize(window.innerWidth, window.innerHeight);
  document.querySelector('#app').append(renderer.domElement);
  const scene = new THREE.Scene();
  scene.background = new THREE.Color(0x1d2a1f);
  scene.add(new THREE.HemisphereLight(0xffffff, 0x335533, 2));
  const sun = new THREE.DirectionalLight(0xffffff, 1.5);
  sun.position.set(20, 40, 10);
  scene.add(sun, new THREE.GridHelper(110, 22, 0x88aa88, 0x446644));
  const camera = new THREE.PerspectiveCamera(45, window.innerWidth / window.innerHeight, 0.1, 500);
  camera.position.set(0, 45, 70);
  camera.lookAt(0, 0, 0);
  window.addEventListener('resize', () => {
    camera.aspect = window.innerWidth / window.innerHeight;
    camera.updateProjectionMatrix();
    renderer.setSize(window.innerWidth, window.innerHeight);
  });
  return { renderer, scene, camera };
}

// Loads the stream, poses it at its first, middle and last frame, then plays it in a loop.
async function playStream(view) {
  const player = new RigPlayer();
  view.scene.add(player.object);
  await player.load(MANIFEST_URL);
  const { startFrame, endFrame } = player;
  const states = [];
  for (const frame of [startFrame, Math.round((startFrame + endFrame) / 2), endFrame]) {
    await player.seek(frame);
    view.renderer.render(view.scene, view.camera);
    states.push(player.state());
  }
  const { calls, triangles } = view.renderer.info.render;
  let last = performance.now();
  player.play();
  view.renderer.setAnimationLoop((now) => {
    player.update((now - last) / 1000);  // seconds since the previous frame
    last = now;
    view.renderer.render(view.scene, view.camera);
  });
  return { startFrame, endFrame, states, render: { calls, triangles } };
}

// The dashboard component in a corner of the page: loads the whole stream, then shows the figures
// of the whole match (the playhead at the last frame).
async function showDashboard() {
  const board = new RigDashboard(document.querySelector('#dashboard'), { autoplay: false, viewerUrl: null });
  await board.load(MANIFEST_URL);
  await new Promise((resolve) => {
    if (board.state().complete) resolve();
    else board.feed.addEventListener('ended', resolve, { once: true });
  });
  board.seek(board.state().endFrame);
  const { rigs, figuresFrame } = board.state();
  return { figuresFrame, rigs: rigs.map(({ id, distance, topSpeed, sprints }) => ({ id, distance, topSpeed, sprints })) };
}

// Runs each step on its own so one failure does not hide the others.
async function step(results, name, run, describe) {
  try {
    results[name] = await run();
    report(`${name}: ${describe(results[name])}`);
  } catch (error) {
    results[name] = { error: String(error) };
    report(`${name}: FAILED ${error}`);
    console.error(`${name} failed:`, error);
  }
}

async function main() {
  const results = {};
  const bytes = await fetchBytes(SEGMENT_URL);
  const frames = (s) => `${s.rigCount} rigs, frames ${s.startFrame}-${s.endFrame}`;
  await step(results, 'decode', () => decodeOnMainThread(bytes), (s) => `${frames(s)} (${s.variant} module)`);
  await step(results, 'workers', () => decodeInWorkers(bytes), (s) => `${frames(s)} (2 workers)`);
  await step(results, 'player', () => playStream(createScene()), (p) => `playing frames ${p.startFrame}-${p.endFrame}`);
  await step(results, 'dashboard', showDashboard, (d) => `${d.rigs.length} rigs, figures up to frame ${d.figuresFrame}`);
  const failed = Object.entries(results).filter(([, r]) => r.error).map(([name, r]) => `${name}: ${r.error}`);
  if (failed.length) window.exampleError = failed.join('; ');
  window.exampleResult = results;
}

main().catch((error) => {
  report(`FAILED ${error}`);
  window.exampleError = String(error);
});
