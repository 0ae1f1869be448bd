// The rigstream viewer page: a full-window three.js scene playing a segment or manifest given by
// ?src= (default: the bundled recorded example), with orbit/follow cameras, timeline scrubber,
// rig list, labels, live indicator and an error banner. Exposes window.rigstreamViewer
// (docs/player.md: ready, seek, pause, play, state).
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import { CSS2DRenderer } from 'three/addons/renderers/CSS2DRenderer.js';
import { RigPlayer } from '../three/index.js';
import { NearestLabels, DEFAULT_LABEL_COUNT } from './labels.js';

const DEFAULT_SRC = '/examples/data/recorded/manifest.json';
const params = new URLSearchParams(location.search);
const $ = (id) => document.getElementById(id);

// --- scene
const container = $('scene');
// Software rasterisers (SwiftShader in headless Chromium, llvmpipe) get a cheaper setup: no MSAA,
// hard shadows from a smaller map. ?quality=high|low overrides.
function softwareGl() {
  const gl = document.createElement('canvas').getContext('webgl2');
  const info = gl && gl.getExtension('WEBGL_debug_renderer_info');
  const name = info ? String(gl.getParameter(info.UNMASKED_RENDERER_WEBGL)) : '';
  gl?.getExtension('WEBGL_lose_context')?.loseContext();
  return /swiftshader|llvmpipe|software/i.test(name);
}
const lowQuality = params.get('quality') ? params.get('quality') === 'low' : softwareGl();
const renderer = new THREE.WebGLRenderer({ antialias: !lowQuality, preserveDrawingBuffer: params.get('preserve') === '1' });
renderer.setPixelRatio(lowQuality ? 1 : Math.min(window.devicePixelRatio, 2));
renderer.setSize(window.innerWidth, window.innerHeight);
renderer.shadowMap.enabled = params.get('shadows') !== '0';
renderer.shadowMap.type = lowQuality ? THREE.PCFShadowMap : THREE.PCFSoftShadowMap;
container.appendChild(renderer.domElement);
const labelRenderer = new CSS2DRenderer();
labelRenderer.setSize(window.innerWidth, window.innerHeight);
labelRenderer.domElement.style.cssText = 'position:fixed;inset:0;pointer-events:none';
container.appendChild(labelRenderer.domElement);

const scene = new THREE.Scene();
scene.background = new THREE.Color(0x9fb7cf);
scene.fog = new THREE.Fog(0x9fb7cf, 80, 260);
const camera = new THREE.PerspectiveCamera(45, window.innerWidth / window.innerHeight, 0.05, 500);
camera.position.set(0, 2, 6);
const controls = new OrbitControls(camera, renderer.domElement);
controls.target.set(0, 1, 0);
controls.enableDamping = true;

scene.add(new THREE.HemisphereLight(0xdfefff, 0x4a5a3a, 1.4));
const sun = new THREE.DirectionalLight(0xffffff, 2.2);
sun.position.set(20, 40, 15);
sun.castShadow = true;
sun.shadow.mapSize.set(lowQuality ? 1024 : 2048, lowQuality ? 1024 : 2048);
Object.assign(sun.shadow.camera, { left: -20, right: 20, top: 20, bottom: -20, near: 1, far: 120 });
scene.add(sun, sun.target);

// pushed back in depth so grid and pitch lines on it never z-fight
const ground = new THREE.Mesh(new THREE.PlaneGeometry(400, 400), new THREE.MeshStandardMaterial({
  color: 0x4f7a43, roughness: 1, polygonOffset: true, polygonOffsetFactor: 2, polygonOffsetUnits: 2 }));
ground.rotation.x = -Math.PI / 2;
ground.receiveShadow = true;
ground.name = 'ground';
scene.add(ground);
const grid = new THREE.GridHelper(120, 120, 0x2f4a28, 0x3f6436);
grid.position.y = 0.002;
scene.add(grid);
let pitch = null;

// A football pitch (105 x 68 m) drawn when the data spans a pitch-sized area.
function addPitch() {
  if (pitch) return;
  const pts = [];
  const seg = (a, b) => pts.push(new THREE.Vector3(a[0], 0.02, a[1]), new THREE.Vector3(b[0], 0.02, b[1]));
  const rect = (x0, z0, x1, z1) => { seg([x0, z0], [x1, z0]); seg([x1, z0], [x1, z1]); seg([x1, z1], [x0, z1]); seg([x0, z1], [x0, z0]); };
  rect(-52.5, -34, 52.5, 34); seg([0, -34], [0, 34]);
  rect(-52.5, -20.16, -36, 20.16); rect(36, -20.16, 52.5, 20.16);
  rect(-52.5, -9.16, -47, 9.16); rect(47, -9.16, 52.5, 9.16);
  for (let i = 0; i < 48; i++) {
    const a = (i / 48) * Math.PI * 2, b = ((i + 1) / 48) * Math.PI * 2;
    seg([9.15 * Math.cos(a), 9.15 * Math.sin(a)], [9.15 * Math.cos(b), 9.15 * Math.sin(b)]);
  }
  pitch = new THREE.LineSegments(new THREE.BufferGeometry().setFromPoints(pts), new THREE.LineBasicMaterial({ color: 0xffffff }));
  pitch.name = 'pitch';
  scene.add(pitch);
  grid.visible = false;
}

// --- player
// ?maxrigs=N: a whole number from 1 to 100000, else the player's default.
function maxRigsParam() {
  const n = Number(params.get('maxrigs'));
  return Number.isInteger(n) && n >= 1 && n <= 100000 ? n : null;
}
const player = new RigPlayer({ parent: scene, loop: params.get('loop') !== '0',
  timeline: params.has('cache') ? { maxCachedSegments: Number(params.get('cache')) } : {},
  targetLatency: params.has('latency') ? Number(params.get('latency')) : null,
  staleSeconds: params.has('stale') ? Number(params.get('stale')) : null,
  ...(maxRigsParam() ? { maxRigs: maxRigsParam() } : {}) });
player.setSpeed(Number(params.get('speed') || 1));
const labels = new NearestLabels(scene, player, params.has('labels') ? Number(params.get('labels')) : DEFAULT_LABEL_COUNT);

// The error banner: one line per distinct message, a repeat adds a count to its line (a failing
// manifest poll is one line, not one per poll). At most MAX_ERROR_LINES lines. When full, a new
// segment or rig error takes the place of the oldest manifest line, so those stay visible; a new
// manifest line is only counted below the list (evicting older manifest lines would churn: a
// manifest reporting 60 problems on every poll would replace lines forever and count none).
const MAX_ERROR_LINES = 50;
const errorLines = new Map(); // message -> {message, kind, count, li}
let errorsNotShown = 0;

function errorText(line) {
  return line.count > 1 ? `${line.message} (×${line.count})` : line.message;
}

function showError(message, kind = 'segment') {
  let line = errorLines.get(message);
  if (!line && errorLines.size >= MAX_ERROR_LINES && !dropErrorLineFor(kind)) {
    errorsNotShown++;
    $('errors-more').textContent = `${errorsNotShown} more not shown`;
    $('errors-more').hidden = false;
    return;
  }
  if (line) line.count++;
  else {
    line = { message, kind, count: 1, li: document.createElement('li') };
    errorLines.set(message, line);
    $('errors-list').appendChild(line.li);
  }
  line.li.textContent = errorText(line);
  $('errors').hidden = false;
}

// Frees a line for a new error of `kind`: the oldest manifest line, else (not for a manifest
// error) the oldest line. False when nothing may go.
function dropErrorLineFor(kind) {
  const lines = [...errorLines.values()];
  const victim = kind === 'manifest' ? null : lines.find((l) => l.kind === 'manifest') ?? lines[0];
  if (!victim) return false;
  victim.li.remove();
  errorLines.delete(victim.message);
  return true;
}
$('errors-close').addEventListener('click', () => {
  $('errors').hidden = true;
  $('errors-list').textContent = '';
  $('errors-more').hidden = true;
  errorLines.clear();
  errorsNotShown = 0;
});

function describe(err) {
  const where = err.url ? `${decodeURIComponent(new URL(err.url, location.href).pathname.split('/').pop())}: ` : '';
  return `${where}${err.message}${err.code ? ` [${err.code}]` : ''}`;
}
player.addEventListener('segmenterror', (e) => showError(describe(Object.assign(e.detail.error, { url: e.detail.error.url || e.detail.url }))));
player.addEventListener('manifesterror', (e) => showError(`manifest: ${e.detail.error.message}`, 'manifest'));
// A rig the decoder could not read in one segment (partial decoding): the segment's other rigs play.
player.addEventListener('rigerror', (e) => {
  const d = e.detail;
  showError(describe({ url: d.url, message: `rig ${d.id ?? '?'} not shown in frames ${d.startFrame}-${d.endFrame}: ${d.path ? `${d.path}: ` : ''}${d.message}`, code: d.code }));
});
player.addEventListener('restart', (e) => showError(`live stream restarted (${e.detail.reason}): following the new one`, 'manifest'));
player.addEventListener('riglimit', (e) => showError(`more than ${e.detail.limit} rigs: the others are not drawn`, 'other'));
player.addEventListener('rigadded', (e) => addRigToList(e.detail.id, e.detail.model));
player.addEventListener('rigremoved', (e) => removeRig(e.detail.id));
player.addEventListener('buffered', () => { uiDirty = true; });

let loadingBytes = { loaded: 0, total: 0 };
player.addEventListener('progress', (e) => { loadingBytes = e.detail; });

// --- rig list, labels, follow camera
function addRigToList(id, model) {
  const info = player.rigInfo.get(id);
  const li = document.createElement('li');
  li.dataset.id = id;
  const box = document.createElement('input');
  box.type = 'checkbox';
  box.checked = true;
  box.title = 'show/hide';
  box.addEventListener('change', () => { player.setRigHidden(id, !box.checked); });
  const swatch = document.createElement('span');
  swatch.className = 'swatch';
  swatch.style.background = model.color && model.kind !== 'ball' ? `#${model.color.getHexString()}` : '#fff';
  const name = document.createElement('span');
  name.className = 'name';
  name.textContent = info.name || id;
  name.title = `${id} (${info.type})`;
  const follow = document.createElement('button');
  follow.textContent = 'follow';
  follow.addEventListener('click', () => { $('camera-mode').value = id; setCameraMode(id); });
  li.append(box, swatch, name, follow);
  $('rigs').appendChild(li);
  const option = document.createElement('option');
  option.value = id;
  option.textContent = `follow ${info.name || id}`;
  $('camera-mode').appendChild(option);
  // ?follow=ID (the dashboard's "follow in 3D" link): follow that rig once it appears.
  if (params.get('follow') === id && !followedFromUrl) { followedFromUrl = true; $('camera-mode').value = id; setCameraMode(id); }
  uiDirty = true;
}

function removeRig(id) {
  const li = $('rigs').querySelector(`li[data-id="${CSS.escape(id)}"]`);
  if (li) li.remove();
  const option = $('camera-mode').querySelector(`option[value="${CSS.escape(id)}"]`);
  if (option) option.remove();
  if (cameraMode === id) setCameraMode('orbit');
}

let cameraMode = 'orbit';
let followedFromUrl = false;
const lastFollow = new THREE.Vector3();
function setCameraMode(mode) {
  cameraMode = mode;
  const model = player.models.get(mode);
  if (model) { model.labelAnchor(lastFollow); lastFollow.y = 0; }
}
$('camera-mode').addEventListener('change', (e) => setCameraMode(e.target.value));

const anchor = new THREE.Vector3();
const followDelta = new THREE.Vector3();
const SUN_OFFSET = new THREE.Vector3(20, 40, 15);
const labelsToggle = $('labels-toggle');
// Per frame, allocation-free: labels for the followed and the nearest rigs, the follow camera.
function updateLabelsAndFollow() {
  labels.update(camera, cameraMode, labelsToggle.checked);
  const followed = player.models.get(cameraMode);
  if (followed && followed.object.visible) {
    followed.labelAnchor(anchor);
    anchor.y = 0;
    followDelta.subVectors(anchor, lastFollow);
    camera.position.add(followDelta);
    controls.target.add(followDelta);
    lastFollow.copy(anchor);
  }
  sun.target.position.copy(controls.target);
  sun.position.copy(controls.target).add(SUN_OFFSET);
}

// Frames the camera on every rig present (once, after loading).
function frameRigs() {
  const box = new THREE.Box3();
  for (const rig of player.state().rigs) for (const j of rig.joints) box.expandByPoint(new THREE.Vector3(...j));
  if (box.isEmpty()) return;
  const size = box.getSize(new THREE.Vector3());
  const center = box.getCenter(new THREE.Vector3());
  if (Math.max(size.x, size.z) > 25) {
    // a match: look at the play around the centroid from the stand, not at the whole pitch
    addPitch();
    const centroid = new THREE.Vector3();
    const rigs = player.state().rigs;
    for (const rig of rigs) centroid.add(new THREE.Vector3(...rig.joints[0]));
    centroid.divideScalar(rigs.length).setY(0.8);
    controls.target.copy(centroid);
    camera.position.copy(centroid).add(new THREE.Vector3(4, 9, 18));
    controls.update();
    return;
  }
  const radius = Math.max(1.5, size.length() / 2);
  controls.target.copy(center);
  camera.position.copy(center).add(new THREE.Vector3(radius * 0.5, radius * 0.6, radius * 2.4));
  camera.far = Math.max(500, radius * 10);
  camera.updateProjectionMatrix();
  controls.update();
}

// --- controls
let uiDirty = true;
const scrubber = $('scrubber');
$('play').addEventListener('click', () => (player.playing ? api.pause() : api.play()));
$('speed').value = String(player.speed);
$('speed').addEventListener('change', (e) => player.setSpeed(Number(e.target.value)));
let scrubbing = false;
scrubber.addEventListener('input', () => { scrubbing = true; player.seek(Number(scrubber.value)); });
scrubber.addEventListener('change', () => { scrubbing = false; });
window.addEventListener('keydown', (e) => {
  if (e.target instanceof HTMLInputElement || e.target instanceof HTMLSelectElement) return;
  if (e.code === 'Space') { e.preventDefault(); player.playing ? api.pause() : api.play(); }
  if (e.code === 'ArrowRight') player.seek(Math.floor(player.frame) + 1);
  if (e.code === 'ArrowLeft') player.seek(Math.ceil(player.frame) - 1);
});
window.addEventListener('resize', () => {
  camera.aspect = window.innerWidth / window.innerHeight;
  camera.updateProjectionMatrix();
  renderer.setSize(window.innerWidth, window.innerHeight);
  labelRenderer.setSize(window.innerWidth, window.innerHeight);
});

function updateUi() {
  const start = player.startFrame ?? 0, end = player.endFrame ?? 0;
  $('play').textContent = player.playing ? '❚❚' : '▶';
  if (uiDirty) {
    scrubber.min = String(start);
    scrubber.max = String(end);
    const span = Math.max(1, end - start + 1);
    const bar = $('buffered');
    bar.textContent = '';
    for (const [a, b] of player.timeline ? player.timeline.bufferedRanges() : []) {
      const div = document.createElement('div');
      div.style.left = `${((a - start) / span) * 100}%`;
      div.style.width = `${((b - a + 1) / span) * 100}%`;
      bar.appendChild(div);
    }
    const present = new Set(player.presentRigs());
    for (const li of $('rigs').children) li.classList.toggle('absent', !present.has(li.dataset.id));
    $('rig-count').textContent = `${present.size} rigs at this frame`;
    uiDirty = false;
  }
  if (!scrubbing) scrubber.value = String(Math.floor(player.frame));
  const fps = player.fps;
  $('time').textContent = `frame ${Math.floor(player.frame)}  ${(player.frame / fps).toFixed(2)} s`;
  const live = $('live');
  live.hidden = !player.isLive;
  if (player.isLive) {
    const s = player.liveState;
    const stalled = s.mode === 'stalled';
    const atEdge = !stalled && s.latency <= player.targetLatency * 1.5 + 0.5;
    live.classList.toggle('at-edge', atEdge);
    live.classList.toggle('stalled', stalled);
    $('live-text').textContent = stalled ? `LIVE: source not updating for ${Math.floor(s.stalledFor)} s`
      : `LIVE ${s.latency.toFixed(1)} s behind${s.mode !== 'live' ? ` (${s.mode})` : ''}`;
  }
  const settled = !player.timeline || player.timeline.isSettled(Math.floor(player.frame));
  $('loading').hidden = settled;
  if (!settled) {
    const pct = loadingBytes.total ? Math.round((100 * loadingBytes.loaded) / loadingBytes.total) : 0;
    $('loading-text').textContent = `loading segments… ${pct}%`;
    $('loading-bar').firstElementChild.style.width = `${pct}%`;
  }
}

// --- frame loop with a frame-time probe
const clock = new THREE.Clock();
const frameTimes = [];
const cpuTimes = [];
let uiCounter = 0;
renderer.setAnimationLoop(() => {
  const dt = clock.getDelta();
  const t0 = performance.now();
  player.update(dt);
  updateLabelsAndFollow();
  controls.update();
  renderer.render(scene, camera);
  labelRenderer.render(scene, camera);
  cpuTimes.push(performance.now() - t0);
  frameTimes.push(dt * 1000);
  if (frameTimes.length > 240) { frameTimes.shift(); cpuTimes.shift(); }
  if (++uiCounter % 6 === 0 || uiDirty) updateUi();
});
player.addEventListener('rigschange', () => { uiDirty = true; });

function mean(list) { return list.length ? list.reduce((a, b) => a + b, 0) / list.length : 0; }

// --- source menu: the bundled streams the server lists (recorded match, live game, BVH clips)
async function fillSourceMenu() {
  const menu = $('source-select');
  let sources = [];
  try {
    const response = await fetch('/sources.json');
    if (response.ok) sources = (await response.json()).sources ?? [];
  } catch { /* a plain static server: no menu entries */ }
  for (const { label, src: value } of Array.isArray(sources) ? sources : []) {
    if (typeof label !== 'string' || typeof value !== 'string') continue;
    const o = document.createElement('option');
    o.textContent = label;
    o.value = value;
    menu.appendChild(o);
  }
  menu.addEventListener('change', () => { if (menu.value) location.search = `?src=${encodeURIComponent(menu.value)}`; });
}
fillSourceMenu();

// --- the public API (docs/player.md); extra helpers are for tests and dashboards.
const src = params.get('src') || DEFAULT_SRC;
$('source').textContent = src;
$('dashboard-link').href = `/dashboard?src=${encodeURIComponent(src)}`;
const api = {
  ready: null,
  seek: (frame) => player.seek(Number(frame)).then(() => { uiDirty = true; }),
  pause: () => { player.pause(); uiDirty = true; },
  play: () => { player.play(); uiDirty = true; },
  state: () => player.state(),
  /** Errors shown in the banner, oldest first. */
  errors: () => [...errorLines.values()].map(errorText),
  /** Mean wall time between frames and CPU time of update+render (ms) over the last frames. */
  stats: () => ({ quality: lowQuality ? 'low' : 'high', frames: frameTimes.length, frameMs: mean(frameTimes.slice(1)), cpuMs: mean(cpuTimes), rigs: player.presentRigs().length }),
  /** Places the camera (world coordinates) and its target. */
  view: (position, target) => { cameraMode = 'orbit'; camera.position.set(...position); controls.target.set(...target); controls.update(); },
  /** Screen position in CSS pixels of a world point, for pixel checks. */
  project: (point) => {
    const v = new THREE.Vector3(...point).project(camera);
    return [((v.x + 1) / 2) * window.innerWidth, ((1 - v.y) / 2) * window.innerHeight];
  },
  live: () => ({ live: player.isLive, latency: player.liveState.latency, mode: player.liveState.mode, targetLatency: player.targetLatency, edge: player.endFrame,
    stalledFor: player.liveState.stalledFor, push: !!(player.timeline && player.timeline.pushConnected), badge: $('live').hidden ? null : $('live-text').textContent }),
  buffered: () => (player.timeline ? player.timeline.bufferedRanges() : []),
  cachedSegments: () => (player.timeline ? player.timeline.cachedCount : 0),
  /** The last frame's renderer.info.render ({calls, triangles, ...}) and the labelled rig ids. */
  renderInfo: () => ({ ...renderer.info.render }),
  labelled: () => labels.labelled(),
  cameraPosition: () => camera.position.toArray(),
  player,
};
window.rigstreamViewer = api;
api.ready = (async () => {
  try {
    await player.load(src);
  } catch (err) {
    showError(`cannot play ${src}: ${describe(err)}`);
    throw err;
  }
  if (params.has('frame')) await player.seek(Number(params.get('frame')));
  frameRigs();
  uiDirty = true;
  if (params.get('autoplay') !== '0') player.play();
})();
api.ready.catch(() => {}); // reported in the banner; callers awaiting ready still see the error
