// Load-test harness (tests/load/): the rigstream server as the origin with a live simulated game,
// nginx in front (tools/nginx-cache.sh), and N simulated viewers that follow the live stream the
// way the player does (web/three/timeline.js): poll the manifest every half segment with
// If-None-Match, fetch each new segment once, two at a time. Everything runs on loopback,
// bounded in time; every child is stopped at the end.
import http from 'node:http';
import fs from 'node:fs';
import path from 'node:path';
import crypto from 'node:crypto';
import { spawn } from 'node:child_process';
import { fileURLToPath } from 'node:url';

export const ROOT = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..', '..');
const MAIN = path.join(ROOT, 'web', 'server', 'main.mjs');
const NGINX = path.join(ROOT, 'tools', 'nginx-cache.sh');
const START_TIMEOUT_MS = 20000;
const REQUEST_TIMEOUT_MS = 15000;
const TAIL_SEGMENTS = 3;             // a player joins about its target latency behind the edge

/** The native CLI, as the node tests find it. */
export function cliPath() {
  const cli = process.env.RIGSTREAM_CLI || path.join(ROOT, 'build', 'rigstream');
  if (!fs.existsSync(cli)) throw new Error(`native CLI not found at ${cli}: build it (tools/native-build.sh build) or set RIGSTREAM_CLI`);
  return cli;
}

const sleep = (ms) => new Promise((resolve) => setTimeout(resolve, ms));

/** Starts `command args`, resolves once its stdout matches `ready` (at once when null), and
 *  gives {child, match, stderrLines, stop()}. */
export async function startProcess(command, args, ready, { onStderrLine = null } = {}) {
  const child = spawn(command, args, { stdio: ['ignore', 'pipe', 'pipe'] });
  const killAtExit = () => child.kill('SIGKILL');
  process.on('exit', killAtExit);
  const exited = new Promise((resolve) => child.on('close', (code, signal) => { process.off('exit', killAtExit); resolve({ code, signal }); }));
  const stderrLines = [];
  let rest = '';
  child.stderr.setEncoding('utf8');
  child.stderr.on('data', (chunk) => {
    const lines = (rest + chunk).split('\n');
    rest = lines.pop();
    for (const line of lines) { if (onStderrLine) onStderrLine(line); else stderrLines.push(line); }
  });
  let out = '';
  child.stdout.setEncoding('utf8');
  const match = ready === null ? null : await new Promise((resolve, reject) => {
    const timer = setTimeout(() => reject(new Error(`${path.basename(command)} ${args[0]}: not ready after ${START_TIMEOUT_MS} ms: ${stderrLines.slice(-5).join(' | ')}`)), START_TIMEOUT_MS);
    child.stdout.on('data', (chunk) => {
      out += chunk;
      const m = ready.exec(out);
      if (m) { clearTimeout(timer); resolve(m); }
    });
    exited.then(({ code, signal }) => { clearTimeout(timer); reject(new Error(`${path.basename(command)} exited (${signal || code}) before it was ready: ${stderrLines.slice(-5).join(' | ')}`)); });
  });
  const stop = async () => {
    if (child.exitCode === null && child.signalCode === null) child.kill('SIGTERM');
    const killer = setTimeout(() => child.kill('SIGKILL'), 8000);
    await exited;
    clearTimeout(killer);
  };
  return { child, match, stderrLines, stop };
}

/**
 * The origin: main.mjs with a live simulated game of `segmentSeconds` segments, its request log
 * counted per URL path (origin hits). Returns {base, dataDir, hits: Map, stop()}.
 */
export async function startOrigin({ dataDir, segmentSeconds }) {
  const hits = new Map();
  const count = (line) => {
    const m = / (?:GET|HEAD) (\/\S*)$/.exec(line);
    if (m) hits.set(m[1], (hits.get(m[1]) ?? 0) + 1);
  };
  const proc = await startProcess(process.execPath, [MAIN, '--port', '0', '--log', '--data', dataDir, '--cli', cliPath(),
    '--live-segment', String(segmentSeconds), '--trust-proxy', '127.0.0.1'], /http:\/\/127\.0\.0\.1:(\d+)\//, { onStderrLine: count });
  return { base: `http://127.0.0.1:${proc.match[1]}`, dataDir, hits, stop: proc.stop };
}

/** nginx (tools/nginx-cache.sh) in front of `origin`, or serving `staticDir`. Returns {base, stop()}. */
export async function startNginx({ origin = null, staticDir = null }) {
  const args = staticDir ? ['--static', staticDir] : ['--origin', origin];
  const proc = await startProcess('bash', [NGINX, ...args], /^nginx: (http:\/\/127\.0\.0\.1:\d+)\//m);
  return { base: proc.match[1], stop: proc.stop };
}

/** GET with a keep-alive agent; resolves {status, headers, body: Buffer}. */
export function get(agent, url, headers = {}) {
  return new Promise((resolve, reject) => {
    const req = http.get(url, { agent, headers }, (res) => {
      const chunks = [];
      res.on('data', (c) => chunks.push(c));
      res.on('end', () => resolve({ status: res.statusCode, headers: res.headers, body: Buffer.concat(chunks) }));
      res.on('error', reject);
    });
    req.setTimeout(REQUEST_TIMEOUT_MS, () => req.destroy(new Error(`timeout: ${url}`)));
    req.on('error', reject);
  });
}

/**
 * Records when each segment first appears in the manifest file `manifestFile` (the origin's
 * publication time), looking every 20 ms. Returns {publishedAt: Map uri -> ms, latest(), stop()}.
 */
export function watchPublication(manifestFile) {
  const publishedAt = new Map();
  let latest = null;
  const look = () => {
    let m;
    try { m = JSON.parse(fs.readFileSync(manifestFile, 'utf8')); } catch { return; }
    if (!Array.isArray(m.segments)) return;
    latest = m;
    const now = Date.now();
    for (const s of m.segments) if (!publishedAt.has(s.uri)) publishedAt.set(s.uri, now);
  };
  look();
  const timer = setInterval(look, 20);
  return { publishedAt, latest: () => latest, stop: () => clearInterval(timer) };
}

/** Seconds a segment entry covers. */
export const segmentSeconds = (entry, fps) => (entry.endFrame - entry.startFrame + 1) / fps;

/**
 * One viewer: joins at the live edge (the newest TAIL_SEGMENTS), polls the manifest every half
 * segment (0.25..2 s, the player's rule) with If-None-Match, fetches each new segment once (two
 * at a time), until `until()` says stop and it holds every segment of `finalUris()`.
 * Returns {got: Map uri -> {sha256, at}, seenAt: Map uri -> ms, polls, notModified, errors}.
 */
export async function runViewer({ base, manifestPath, stopAt, drainMs, finalUris }) {
  const agent = new http.Agent({ keepAlive: true, maxSockets: 2 });
  const manifestUrl = new URL(manifestPath, base);
  const got = new Map();
  const seenAt = new Map();
  const stats = { got, seenAt, polls: 0, notModified: 0, errors: [] };
  const queue = [];
  let etag = null;
  let pollMs = 500;
  let joined = false;
  let fetching = 0;

  const fetchSegment = async (uri) => {
    fetching++;
    try {
      const res = await get(agent, new URL(uri, manifestUrl));
      if (res.status === 200) got.set(uri, { sha256: sha256(res.body), at: Date.now() });
      else { stats.errors.push(`${uri}: HTTP ${res.status}`); queue.push(uri); }
    } catch (err) {
      stats.errors.push(`${uri}: ${err.message}`);
      queue.push(uri);
    } finally {
      fetching--;
    }
  };
  const pump = () => { while (fetching < 2 && queue.length) fetchSegment(queue.shift()); };

  const poll = async () => {
    stats.polls++;
    const res = await get(agent, manifestUrl, etag ? { 'if-none-match': etag } : {});
    if (res.status === 304) { stats.notModified++; return; }
    if (res.status !== 200) { stats.errors.push(`manifest: HTTP ${res.status}`); return; }
    etag = res.headers.etag ?? null;
    const m = JSON.parse(res.body);
    const segments = m.segments;
    if (segments.length) pollMs = Math.min(2, Math.max(0.25, segmentSeconds(segments[segments.length - 1], m.fps) / 2)) * 1000;
    const now = Date.now();
    const fresh = joined ? segments : segments.slice(-TAIL_SEGMENTS);
    joined = true;
    for (const s of fresh) {
      if (seenAt.has(s.uri)) continue;
      seenAt.set(s.uri, now);
      queue.push(s.uri);
    }
  };

  await sleep(Math.random() * pollMs);  // viewers do not poll in lockstep
  const drainUntil = stopAt + drainMs;
  for (;;) {
    try { await poll(); } catch (err) { stats.errors.push(`manifest: ${err.message}`); }
    pump();
    const now = Date.now();
    if (now >= stopAt) {
      const holdsAll = expectedSince(finalUris(), seenAt.keys().next().value).every((u) => got.has(u));
      if ((holdsAll && !fetching && !queue.length) || now >= drainUntil) break;
    }
    await sleep(pollMs);
  }
  while (fetching) await sleep(20);
  agent.destroy();
  return stats;
}

// The segments of the final manifest a viewer that first saw `first` must hold: from it on.
function expectedSince(finalUris, first) {
  return finalUris.slice(Math.max(0, finalUris.indexOf(first)));
}

export function sha256(bytes) {
  return crypto.createHash('sha256').update(bytes).digest('hex');
}

/** The p-th percentile (0..100) of numbers (nearest rank). */
export function percentile(values, p) {
  if (!values.length) return NaN;
  const sorted = [...values].sort((a, b) => a - b);
  return sorted[Math.min(sorted.length - 1, Math.max(0, Math.ceil((p / 100) * sorted.length) - 1))];
}

/**
 * The whole experiment: origin + nginx + `viewers` viewers for `seconds` seconds of live game.
 * Returns the figures bench/serving.md reports and the test checks.
 */
export async function liveThroughCache({ viewers, seconds, segment = 1, dataDir, log = () => {} }) {
  const origin = await startOrigin({ dataDir, segmentSeconds: segment });
  let nginx = null;
  let publication = null;
  try {
    nginx = await startNginx({ origin: origin.base });
    const liveDir = path.join(dataDir, 'live');
    publication = watchPublication(path.join(liveDir, 'manifest.json'));
    // the first segments: a viewer joining now has a tail to fetch
    for (let t0 = Date.now(); (publication.latest()?.segments.length ?? 0) < TAIL_SEGMENTS; await sleep(50)) {
      if (Date.now() - t0 > START_TIMEOUT_MS) throw new Error('the simulator wrote no live manifest');
    }
    log(`origin ${origin.base}, nginx ${nginx.base}, ${viewers} viewers for ${seconds} s`);
    const stopAt = Date.now() + seconds * 1000;
    let finalUris = null;
    const finalList = () => finalUris ?? (Date.now() >= stopAt ? (finalUris = publication.latest().segments.map((s) => s.uri)) : []);
    const results = await Promise.all(Array.from({ length: viewers }, () => runViewer({
      base: nginx.base, manifestPath: '/examples/data/live/manifest.json', stopAt, drainMs: 8000, finalUris: finalList })));
    return summarise({ results, origin, publication, liveDir, finalUris: finalList(), seconds, viewers });
  } finally {
    publication?.stop();
    await nginx?.stop();
    await origin.stop();
  }
}

function summarise({ results, origin, publication, liveDir, finalUris, seconds, viewers }) {
  const manifest = publication.latest();
  const byUri = new Map(manifest.segments.map((s) => [s.uri, s]));
  const duration = segmentSeconds(manifest.segments[manifest.segments.length - 1], manifest.fps);
  // docs/manifest.md: the manifest's targetLatency, else 3 segment durations, at least 1 s
  const target = manifest.targetLatency ?? Math.max(1, 3 * duration);
  const hashes = new Map();
  const hashOf = (uri) => hashes.get(uri) ?? hashes.set(uri, sha256(fs.readFileSync(path.join(liveDir, uri)))).get(uri);
  const latencies = [], staleness = [], problems = [];
  let fetched = 0;
  for (const [i, r] of results.entries()) {
    const expected = expectedSince(finalUris, r.seenAt.keys().next().value);
    for (const uri of expected) {
      const g = r.got.get(uri);
      if (!g) { problems.push(`viewer ${i}: ${uri} missing`); continue; }
      if (g.sha256 !== hashOf(uri)) problems.push(`viewer ${i}: ${uri} differs from the origin's file`);
    }
    for (const [uri, g] of r.got) {
      fetched++;
      const published = publication.publishedAt.get(uri);
      // the tail a viewer joins with was published before it came: no latency to speak of
      if (published === undefined || expected.indexOf(uri) < TAIL_SEGMENTS) continue;
      latencies.push((g.at - published) / 1000 + segmentSeconds(byUri.get(uri) ?? manifest.segments[0], manifest.fps));
      staleness.push((r.seenAt.get(uri) - published) / 1000);
    }
  }
  const segmentHits = [...origin.hits].filter(([p]) => /\/seg-\d+\.json$/.test(p));
  const manifestHits = origin.hits.get('/examples/data/live/manifest.json') ?? 0;
  const polls = results.reduce((n, r) => n + r.polls, 0);
  const errors = results.flatMap((r) => r.errors);
  const requests = polls + fetched;
  const originRequests = segmentHits.reduce((n, [, c]) => n + c, 0) + manifestHits;
  return {
    viewers, seconds, segmentSeconds: duration, targetLatency: target, segments: finalUris.length,
    originSegmentHits: Object.fromEntries(segmentHits), maxHitsPerSegment: Math.max(0, ...segmentHits.map(([, c]) => c)),
    originSegmentRequests: segmentHits.reduce((n, [, c]) => n + c, 0), segmentsFetched: fetched,
    originManifestHits: manifestHits, manifestPolls: polls, requests, originRequests,
    hitRatio: requests ? 1 - originRequests / requests : 0,
    latencyP50: percentile(latencies, 50), latencyP95: percentile(latencies, 95), latencyMax: percentile(latencies, 100),
    stalenessP95: percentile(staleness, 95), errors, problems,
  };
}
