// MatchFeed: every segment of a source (a segment, or a manifest recorded or live) decoded in frame
// order on the ground plane, with the motion metrics of the core (docs/metrics.md) fed as each one
// arrives. A dashboard needs the whole match behind the playhead (distance covered so far, speed
// over time), unlike the 3D player's window of segments around it, so this keeps:
//   - per segment and rig, only the root positions and the core's smoothed speed (x, z, speed per
//     frame: a 90-minute, 23-rig match is about 60 MB), copied out of the decoded segment, which
//     is freed at once;
//   - per segment, the figures the metrics gave after it (a few numbers per rig and team), so the
//     table at any playhead is what the core computed up to that segment,
//     never recomputed in JavaScript (docs/dashboard.md, "What the numbers are").
// Events: 'segment' (one more ingested), 'progress', 'error' ({detail: {error, url}}), 'ended',
// 'restart' (a live stream started again at lower frames: everything was reset), 'stalled'.
import { parseManifest, sniffManifest, restartReason } from '../three/manifest.js';
import { fetchBytes } from '../three/fetch.js';
import { defaultTargetLatency, liveRetryDelays } from '../three/live.js';

/** The per-rig figures kept after every segment (names as in the metrics JSON, plus the sum of
 *  the run and sprint bands, the "high-speed distance" of physical reports). */
export const RIG_COLUMNS = ['distance', 'speed', 'topSpeed', 'sprints', 'highSpeedDistance', 'accelerations', 'decelerations', 'lastFrame'];
/** The per-team figures kept after every segment. */
export const TEAM_COLUMNS = ['players', 'centroidX', 'centroidZ', 'width', 'depth', 'meanDistance'];

const DEFAULTS = {
  concurrency: 3,          // segment fetches in flight
  maxSegments: 6 * 3600,   // segments kept (6 hours of 1 s segments); older ones are dropped
  stalledSeconds: 10,      // a live manifest without a new segment for this long is 'stalled'
  liveRetries: 4,          // retries at most of a listed live segment that answers 404 (the player's)
};

export class MatchFeed extends EventTarget {
  /**
   * @param decoder a rigstream Decoder (createDecoder()) of the main thread: the metrics live in
   *   its WASM instance and read each decoded segment in place
   * @param options {metrics: createMetrics() options, decode: decoder.decode() options (default
   *   { fields: ['loc'], partial: true }: positions are all a dashboard reads, and one corrupt rig
   *   stream loses that rig for that segment only),
   *   concurrency, maxSegments, stalledSeconds, liveRetries, targetLatency (live: retries of a
   *   404 segment stay within half of it, as the player's), pollSeconds}
   */
  constructor(decoder, options = {}) {
    super();
    this.decoder = decoder;
    this.options = { ...DEFAULTS, ...options, decode: options.decode ?? { fields: ['loc'], partial: true } };
    this.metrics = decoder.createMetrics(this.options.metrics ?? {});
    this.url = null;
    this.fps = 30;
    this.live = false;
    this.ended = false;
    this.stalled = false;
    this.targetLatency = null;
    this.streamId = null;     // the manifest's `stream`, when it has one
    this.entries = [];        // manifest entries in frame order: {url, startFrame, endFrame, state}
    this._entryByUrl = new Map();
    this.segments = [];       // ingested: {startFrame, endFrame, rigs: Map id -> track, rigTable, teamTable}
    this.rigIds = [];         // every rig seen, in order of first appearance (rows of rigTable)
    this.rigInfo = new Map(); // id -> {id, type, team, index}
    this.teamIds = [];
    this.errors = 0;
    this.liveEdgeTime = 0;    // performance.now() of the last new live segment
    this._cursor = 0;         // index into entries of the next segment to ingest
    this._inFlight = new Map();
    this._closed = false;
    this._pollTimer = null;
    this._generation = 0;     // bumped by a restart: answers of the old stream are dropped
  }

  /** Opens a segment or manifest URL. Resolves once the source is known (a single segment:
   *  ingested); segments of a manifest then arrive as 'segment' events. Rejects with
   *  RigLoadError / ManifestError when the source cannot be used at all. */
  async open(url) {
    this.url = new URL(url, globalThis.location ? globalThis.location.href : undefined).href;
    const bytes = await this._fetch(this.url, 'no-cache');
    const json = sniffManifest(bytes);
    if (!json) {
      this.entries = [{ url: this.url, startFrame: 0, endFrame: 0, state: 'fetched', bytes }];
      this.ended = true;
      await this._drain();
      return this;
    }
    this._applyManifest(parseManifest(json, this.url));
    this._pump();
    if (this.live) this._schedulePoll();
    return this;
  }

  /** True once every listed segment of a recorded source was ingested or skipped. */
  get complete() { return !this.live && this._cursor >= this.entries.length; }

  /** First and last frame ingested (null before the first segment). */
  get startFrame() { return this.segments.length ? this.segments[0].startFrame : null; }
  get endFrame() { return this.segments.length ? this.segments[this.segments.length - 1].endFrame : null; }
  /** Last frame the source lists (live: the live edge as of the last manifest). */
  // Entries are only appended past the newest listed frame, so the last one is the newest.
  get listedEndFrame() { return this.entries.length ? this.entries[this.entries.length - 1].endFrame : null; }
  get loadedCount() { return this._cursor; }
  get totalCount() { return this.entries.length; }

  /** The ingested segment holding `frame` (the last one starting at or before it), or null. */
  segmentAt(frame) {
    const i = this._indexAt(frame);
    return i < 0 ? null : this.segments[i];
  }

  /**
   * The figures of the metrics as of the playhead: those after the last segment that ends at or
   * before `frame` (so every frame they count is at or before it). {frame, rigs: [{id, team, type,
   * ...RIG_COLUMNS}], teams: [{id, ...TEAM_COLUMNS}]}, or null before the first segment ends.
   */
  figuresAt(frame) {
    let i = this._indexAt(frame);
    while (i >= 0 && this.segments[i].endFrame > frame) i--;
    if (i < 0) return null;
    const s = this.segments[i];
    // Asked every animation frame: the rows are made once per segment shown.
    if (this._figures?.segment === s) return this._figures.value;
    const rigs = [];
    for (let r = 0; r < s.rigCount; r++) {
      const info = this.rigInfo.get(this.rigIds[r]);
      const row = { id: info.id, team: info.team, type: info.type };
      RIG_COLUMNS.forEach((name, c) => { row[name] = s.rigTable[r * RIG_COLUMNS.length + c]; });
      if (row.lastFrame >= 0) rigs.push(row);
    }
    const teams = [];
    for (let t = 0; t < s.teamCount; t++) {
      const row = { id: this.teamIds[t] };
      TEAM_COLUMNS.forEach((name, c) => { row[name] = s.teamTable[t * TEAM_COLUMNS.length + c]; });
      teams.push(row);
    }
    const value = { frame: s.endFrame, rigs, teams };
    this._figures = { segment: s, value };
    return value;
  }

  /** Ground positions at `frame` (linear between frames): Map id -> [x, z] of rigs present then. */
  positionsAt(frame) {
    const out = new Map();
    const s = this.segmentAt(frame);
    if (!s) return out;
    for (const [id, track] of s.rigs) {
      const p = sampleTrack(track, frame);
      if (p) out.set(id, p);
    }
    return out;
  }

  /** The path of `id` over the `seconds` before `frame`: [x0, z0, x1, z1, ...] at every frame. */
  trail(id, frame, seconds) {
    const from = frame - seconds * this.fps;
    const points = [];
    for (let i = Math.max(0, this._indexAt(from)); i < this.segments.length && this.segments[i].startFrame <= frame; i++) {
      const track = this.segments[i].rigs.get(id);
      if (!track) continue;
      const a = Math.max(track.start, Math.ceil(from)), b = Math.min(track.end, Math.floor(frame));
      for (let f = a; f <= b; f++) points.push(track.xz[2 * (f - track.start)], track.xz[2 * (f - track.start) + 1]);
    }
    const track = this.segmentAt(frame)?.rigs.get(id);
    const last = track && sampleTrack(track, frame);
    if (last) points.push(last[0], last[1]);
    return points;
  }

  /**
   * Speed over time up to `frame`: the core's smoothed speed at every frame (MotionMetrics
   * speedTrace), thinned to at most `maxPoints` evenly spaced frames: [seconds[], ...one array per
   * id] (null where the rig had no speed), the shape uPlot takes.
   */
  speedSeries(ids, frame, maxPoints = 20000) {
    const first = this.startFrame;
    if (first === null || frame < first) return [[], ...ids.map(() => [])];
    const step = Math.max(1, Math.ceil((frame - first + 1) / maxPoints));
    const times = [];
    const series = ids.map(() => []);
    let i = 0;   // the segment holding f: frames only move forward, so a cursor finds it
    for (let f = first; f <= frame; f += step) {
      while (i + 1 < this.segments.length && this.segments[i + 1].startFrame <= f) i++;
      const s = this.segments[i];
      times.push(f / this.fps);
      ids.forEach((id, k) => {
        const track = s.rigs.get(id);
        const v = track && f >= track.start && f <= track.end ? track.speed[f - track.start] : NaN;
        series[k].push(Number.isNaN(v) ? null : v);
      });
    }
    return [times, ...series];
  }

  /** The heatmap of a rig, or the sum over a team's rigs, over everything ingested:
   *  {cell, min: [x, z], nx, nz, seconds: Float64Array(nx * nz), max} or null. */
  heatmap(idOrTeam) {
    const ids = this.rigInfo.has(idOrTeam) ? [idOrTeam] : this.rigIds.filter((id) => this.rigInfo.get(id).team === idOrTeam);
    let out = null;
    for (const id of ids) {
      const h = this.metrics.heatmap(id);
      if (!h) continue;
      if (!out) out = { cell: h.cell, min: h.min, nx: h.nx, nz: h.nz, seconds: new Float64Array(h.nx * h.nz), max: 0 };
      if (h.nx !== out.nx || h.nz !== out.nz || h.min[0] !== out.min[0] || h.min[1] !== out.min[1]) continue;  // grids differ without fixed bounds
      h.seconds.forEach((v, k) => { out.seconds[k] += v; });
    }
    if (out) out.max = out.seconds.reduce((a, b) => Math.max(a, b), 0);
    return out;
  }

  close() {
    this._closed = true;
    clearTimeout(this._pollTimer);
    this.metrics.destroy();
  }

  // --- ingest: fetch ahead, decode and feed in frame order

  _pump() {
    if (this._closed) return;
    for (let i = this._cursor; i < this.entries.length && this._inFlight.size < this.options.concurrency; i++) {
      const entry = this.entries[i];
      if (entry.state === 'idle') this._startFetch(entry);
    }
    this._drain();
  }

  _startFetch(entry) {
    entry.state = 'fetching';
    const generation = this._generation;
    const job = this._fetchWithRetries(entry).then((bytes) => {
      if (generation !== this._generation) return;
      entry.bytes = bytes;
      entry.state = 'fetched';
    }, (error) => {
      if (generation !== this._generation) return;
      entry.state = 'failed';
      this._report(error, entry.url);
    }).finally(() => {
      this._inFlight.delete(entry);
      if (generation === this._generation) this._pump();
    });
    this._inFlight.set(entry, job);
  }

  // A live segment listed before its upload ends answers 404 for a moment: it is tried again on
  // the player's schedule (within half the target latency), then skipped (a gap).
  async _fetchWithRetries(entry) {
    const delays = this.live ? liveRetryDelays(this.liveTargetLatency() / 2, this.options.liveRetries) : [];
    for (let attempt = 0; ; attempt++) {
      try {
        return await this._fetch(entry.url, this._revalidate ? 'no-cache' : 'default');
      } catch (error) {
        if (attempt >= delays.length || error.code !== 'HTTP_404' || this._closed) throw error;
        await new Promise((resolve) => setTimeout(resolve, delays[attempt] * 1000));
      }
    }
  }

  /** Seconds behind the live edge: the option, else the manifest's, else the default rule. */
  liveTargetLatency() {
    return this.options.targetLatency || this.targetLatency || defaultTargetLatency(this.segmentSeconds());
  }

  /** Duration of the newest listed segment (1 s when there is none). */
  segmentSeconds() {
    const last = this.entries[this.entries.length - 1];
    return last ? (last.endFrame - last.startFrame + 1) / this.fps : 1;
  }

  // Ingests every fetched segment at the cursor, in order; a failed one is skipped (a gap: the
  // metrics add no distance across it).
  async _drain() {
    let added = false;
    while (this._cursor < this.entries.length) {
      const entry = this.entries[this._cursor];
      if (entry.state === 'failed') { this._cursor++; continue; }
      if (entry.state !== 'fetched') break;
      this._cursor++;
      const bytes = entry.bytes;
      entry.bytes = null;
      entry.state = 'done';
      if (this._ingest(bytes, entry.url)) added = true;
    }
    this.dispatchEvent(new Event('progress'));
    if (this.complete && !this._endedSent) { this._endedSent = true; this.dispatchEvent(new Event('ended')); }
  }

  _ingest(bytes, url) {
    let segment;
    try {
      segment = this.decoder.decode(bytes, this.options.decode);
    } catch (error) {
      this._report(error, url);
      return false;
    }
    for (const e of segment.errors ?? []) {   // a partial decode left these rigs out: a gap for them
      this._report(new Error(`${url.split('/').pop()}: rig ${e.id ?? e.path} left out: ${e.message} [${e.code}]`), url);
    }
    try {
      if (this.segments.length && segment.endFrame <= this.endFrame) return false;  // overlap: nothing new
      this.metrics.add(segment);
      if (!this.segments.length) this.fps = segment.fps;
      this._store(segment);
      if (this.live) {
        this.liveEdgeTime = performance.now();
        this._setStalled(false);
      }
    } catch (error) {
      this._report(error, url);
      return false;
    } finally {
      segment.free();
    }
    if (this.segments.length > this.options.maxSegments) this.segments.shift();
    this.dispatchEvent(new Event('segment'));
    return true;
  }

  _store(segment) {
    const rigs = new Map();
    for (const rig of segment.rigs) {
      const loc = rig.loc;
      const frames = Math.min(rig.frameCount, Math.floor(loc.length / 3));
      if (frames <= 0) continue;
      const xz = new Float32Array(2 * frames);
      for (let f = 0; f < frames; f++) { xz[2 * f] = loc[3 * f]; xz[2 * f + 1] = loc[3 * f + 2]; }
      const trace = this.metrics.speedTrace(rig.id);
      const speed = new Float64Array(frames).fill(NaN);
      if (trace) for (let f = 0; f < frames; f++) speed[f] = trace.speeds[rig.startFrame + f - trace.firstFrame] ?? NaN;
      rigs.set(rig.id, { start: rig.startFrame, end: rig.startFrame + frames - 1, xz, speed });
    }
    const figures = this.metrics.figures();   // numbers, no JSON: this runs after every segment
    for (const r of figures.rigs) {
      if (!this.rigInfo.has(r.id)) {
        this.rigInfo.set(r.id, { id: r.id, type: r.type, team: r.team, index: this.rigIds.length });
        this.rigIds.push(r.id);
      }
    }
    for (const t of figures.teams) if (!this.teamIds.includes(t.id)) this.teamIds.push(t.id);
    const rigTable = new Float64Array(this.rigIds.length * RIG_COLUMNS.length).fill(-1);
    for (const r of figures.rigs) {
      const row = this.rigInfo.get(r.id).index * RIG_COLUMNS.length;
      const values = { ...r, highSpeedDistance: r.run + r.sprint };
      RIG_COLUMNS.forEach((name, c) => { rigTable[row + c] = values[name]; });
    }
    const teamTable = new Float64Array(this.teamIds.length * TEAM_COLUMNS.length);
    for (const t of figures.teams) {
      const row = this.teamIds.indexOf(t.id) * TEAM_COLUMNS.length;
      TEAM_COLUMNS.forEach((name, c) => { teamTable[row + c] = t[name]; });
    }
    this.segments.push({ startFrame: segment.startFrame, endFrame: segment.endFrame, rigs,
      rigTable, rigCount: this.rigIds.length, teamTable, teamCount: this.teamIds.length });
  }

  _indexAt(frame) {
    let lo = 0, hi = this.segments.length - 1, found = -1;
    while (lo <= hi) {
      const mid = (lo + hi) >> 1;
      if (this.segments[mid].startFrame <= frame) { found = mid; lo = mid + 1; } else hi = mid - 1;
    }
    return found;
  }

  // --- the manifest: recorded once, live polled

  _applyManifest(m) {
    this.fps = m.fps ?? this.fps;
    if (m.stream !== null) this.streamId = m.stream;
    this.targetLatency = m.targetLatency ?? this.targetLatency;
    this.live = m.live;
    this.ended = !m.live;
    for (const p of m.problems) this._report(new Error(`manifest ${p.path}: ${p.message}`), this.url);
    const known = this.listedEndFrame;
    let grew = false;
    for (const s of m.segments) {
      if (known !== null && s.endFrame <= known) continue;  // listed already (manifests only grow)
      const entry = { url: s.url, startFrame: s.startFrame, endFrame: s.endFrame, state: 'idle' };
      this.entries.push(entry);
      this._entryByUrl.set(entry.url, entry);
      grew = true;
    }
    return grew;
  }

  _schedulePoll() {
    const last = this.entries[this.entries.length - 1];
    const segmentSeconds = last ? (last.endFrame - last.startFrame + 1) / this.fps : 1;
    const seconds = this.options.pollSeconds ?? Math.min(2, Math.max(0.25, segmentSeconds / 2));
    this._pollTimer = setTimeout(() => this._poll(), seconds * 1000);
  }

  async _poll() {
    if (this._closed) return;
    try {
      const m = parseManifest(sniffManifest(await this._fetch(this.url, 'no-store')) ?? {}, this.url);
      if (this._isRestart(m)) this._restart();
      if (this._applyManifest(m)) this._pump();
      if (!m.live) { this._pump(); return; }  // ended: 'ended' follows once the rest is ingested
      const quiet = (performance.now() - this.liveEdgeTime) / 1000;
      this._setStalled(this.segments.length > 0 && quiet > this.options.stalledSeconds);
    } catch (error) {
      this._report(error, this.url);
    }
    if (!this._closed && this.live) this._schedulePoll();
  }

  // The player's rule (manifest.js): a new stream id, the newest frame moving back, or a known
  // segment URL with another frame range.
  _isRestart(m) {
    return restartReason({ streamId: this.streamId, endFrame: this.listedEndFrame, rangeOf: (url) => this._entryByUrl.get(url) ?? null }, m) !== null;
  }

  _restart() {
    this._generation++;
    this._revalidate = true;   // a restarted writer may reuse names that caches hold as immutable
    this._endedSent = false;
    this.entries = [];
    this._entryByUrl.clear();
    this._figures = null;
    this.segments = [];
    this.rigIds = [];
    this.rigInfo.clear();
    this.teamIds = [];
    this._cursor = 0;
    this._inFlight.clear();
    this.metrics.reset();
    this.dispatchEvent(new Event('restart'));
  }

  _setStalled(stalled) {
    if (stalled === this.stalled) return;
    this.stalled = stalled;
    this.dispatchEvent(new Event('stalled'));
  }

  _report(error, url) {
    this.errors++;
    this.dispatchEvent(new CustomEvent('error', { detail: { error, url } }));
  }

  _fetch(url, cache) {
    return fetchBytes(url, { who: 'MatchFeed', init: { cache }, maxBytes: this.decoder.limits?.maxInputBytes });
  }
}

// Position of a track at a fractional frame: linear between its frames, held at its ends.
function sampleTrack(track, frame) {
  if (frame < track.start - 0.5 || frame > track.end + 0.5) return null;
  const t = Math.min(Math.max(frame - track.start, 0), track.end - track.start);
  const i = Math.floor(t), k = t - i, j = Math.min(i + 1, track.end - track.start);
  const xz = track.xz;
  return [xz[2 * i] + (xz[2 * j] - xz[2 * i]) * k, xz[2 * i + 1] + (xz[2 * j + 1] - xz[2 * i + 1]) * k];
}
