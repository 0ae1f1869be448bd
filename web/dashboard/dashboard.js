// RigDashboard: the live-game dashboard as a component (docs/dashboard.md). A top-down pitch with
// every rig, trails, team shapes and a heatmap; a sortable table and a speed chart of the core's
// motion metrics; timeline controls like the viewer's (play, pause, seek, speed, live badge).
// Give it an element and a source: `new RigDashboard(element).load('/match/manifest.json')`.
import { createDecoder } from 'rigstream';
import { liveControl, extrapolatedEdge } from '../three/live.js';
import { MatchFeed } from './feed.js';
import { PitchView, convexHull } from './pitch.js';
import { RigTable } from './table.js';
import { SpeedChart } from './chart.js';

const SPEEDS = [0.25, 0.5, 1, 2, 4, 8];
const MAX_ERROR_LINES = 20;

export class RigDashboard extends EventTarget {
  /**
   * @param container the element the dashboard fills
   * @param options {decoder: a rigstream Decoder (default: createDecoder() of its own),
   *   pitch: {length = 105, width = 68} metres, trailSeconds = 3, labels = true,
   *   viewerUrl = '/' (the 3D viewer a player can be followed in; null: no link),
   *   metrics: createMetrics() options (default: heatmaps bounded to the pitch),
   *   autoplay = true, targetLatency (live; default the manifest's, else 3 segments),
   *   stalledSeconds = 10 (live: no new segment for this long shows 'source not updating'),
   *   openRetrySeconds = 30 (a source answering 404 or 503 is waited for this long)}
   */
  constructor(container, options = {}) {
    super();
    this.container = container;
    this.options = { trailSeconds: 3, labels: true, viewerUrl: '/', autoplay: true, ...options };
    this.pitchSize = { length: 105, width: 68, ...(options.pitch ?? {}) };
    this.frame = 0;
    this.playing = false;
    this.speed = 1;
    this.selected = new Set();
    this.heatmapTarget = null;
    this.liveState = { live: false, mode: 'recorded', latency: 0, rate: 1 };
    this.errors = new Map();   // message -> count (repeats collapse into one line)
    this.src = null;
    this._figures = null;
    this._heatmap = null;
    this._heatmapSegments = -1;
    this._raf = 0;
    this._last = 0;
    this._build();
  }

  /** Loads a source (a segment or a manifest, recorded or live) and starts playing it. */
  async load(src) {
    this.closeSource();
    this.src = src;
    this._ui.source.textContent = src;
    this._setStatus('loading…');
    const decoder = this.options.decoder ?? (this._ownDecoder ??= await createDecoder());
    const feed = new MatchFeed(decoder, { metrics: this.options.metrics ?? this._defaultMetricsOptions(), decode: this.options.decode,
      ...(this.options.stalledSeconds ? { stalledSeconds: this.options.stalledSeconds } : {}),
      targetLatency: this.options.targetLatency });
    this.feed = feed;
    feed.addEventListener('error', (e) => this._error(e.detail.error));
    feed.addEventListener('segment', () => this._onSegment());
    feed.addEventListener('progress', () => this._onProgress());
    feed.addEventListener('restart', () => { this.frame = 0; this._figures = null; this._heatmapSegments = -1; this._error(new Error('the live stream started again: following the new one')); });
    feed.addEventListener('stalled', () => this.dispatchEvent(new Event('livechange')));
    try {
      await this._openWithRetries(feed, src);
    } catch (error) {   // shown in the page, and the caller hears of it too
      this._error(error);
      this._setStatus(`cannot load ${src}`);
      throw error;
    }
    this.playing = this.options.autoplay;
    this._startLoop();
    return this;
  }

  // A live source opened as its server starts may not exist yet (404, or 503 while a producer's
  // folder is first listed): wait for it, saying so, for up to `openRetrySeconds`.
  async _openWithRetries(feed, src) {
    const deadline = performance.now() + 1000 * (this.options.openRetrySeconds ?? 30);
    for (;;) {
      try {
        return await feed.open(src);
      } catch (error) {
        const waitable = error.code === 'HTTP_404' || error.code === 'HTTP_503';
        if (!waitable || performance.now() > deadline || feed !== this.feed) throw error;
        this._setStatus(`waiting for ${src} (${error.code.replace('_', ' ')})…`);
        await new Promise((resolve) => setTimeout(resolve, 1000));
      }
    }
  }

  play() { this.playing = true; this._syncControls(); }
  pause() { this.playing = false; this._syncControls(); }
  /** Moves the playhead to `frame` (clamped to what is loaded). */
  seek(frame) {
    if (!this.feed || this.feed.startFrame === null) return;
    this.frame = Math.min(Math.max(frame, this.feed.startFrame), this.feed.endFrame);
    this._render(true);
  }
  setSpeed(speed) { this.speed = speed; this._syncControls(); }
  /** Live: back to the target latency behind the live edge. */
  goLive() { if (this.feed?.live) this.frame = this._liveStart(); }

  /** Selects a rig (additive: toggles it in the selection; otherwise it becomes the selection). */
  select(id, additive = false) {
    if (additive) { if (!this.selected.delete(id)) this.selected.add(id); }
    else if (this.selected.size === 1 && this.selected.has(id)) this.selected.clear();
    else this.selected = new Set([id]);
    this._syncLink();
    this._render(true);
    this.dispatchEvent(new Event('selectionchange'));
  }

  /** Shows the heatmap of a rig id or a team id (everything received so far), or none (null). */
  setHeatmap(target) {
    this.heatmapTarget = target || null;
    this._heatmapSegments = -1;
    this._ui.heatmap.value = this.heatmapTarget ?? '';
    this._render(true);
  }

  /**
   * What the dashboard shows, for tests and embedding apps: {src, frame, playing, speed, fps,
   * startFrame, endFrame, loaded, total, complete, live: {...}, figuresFrame, rigs, teams,
   * selected, heatmap, errors}. `rigs` and `teams` are the rows of the table and the team panel
   * (the core's figures after the last segment that ends at or before the playhead).
   */
  state() {
    const feed = this.feed;
    const figures = this._figures;
    return {
      src: this.src, frame: this.frame, playing: this.playing, speed: this.speed, fps: feed?.fps ?? null,
      startFrame: feed?.startFrame ?? null, endFrame: feed?.endFrame ?? null,
      loaded: feed?.loadedCount ?? 0, total: feed?.totalCount ?? 0, complete: !!feed?.complete,
      live: { ...this.liveState, stalled: !!feed?.stalled, ended: !!feed && !feed.live && feed.entries.length > 0 },
      figuresFrame: figures?.frame ?? null,
      rigs: figures ? figures.rigs.map((r) => ({ ...r })) : [],
      teams: figures ? figures.teams.map((t) => ({ ...t })) : [],
      selected: [...this.selected], heatmap: this.heatmapTarget,
      errors: [...this.errors].map(([message, count]) => ({ message, count })),
    };
  }

  /** Stops following the current source (the dashboard stays, empty). */
  closeSource() {
    cancelAnimationFrame(this._raf);
    this._raf = 0;
    this.feed?.close();
    this.feed = null;
    this._figures = null;
    this.errors.clear();
    this._renderErrors();
  }

  dispose() {
    this.closeSource();
    this._chart.destroy();
    this._ownDecoder?.destroy();
    this._resizeObserver?.disconnect();
    this.container.replaceChildren();
  }

  // --- the page inside the container

  _build() {
    const root = el('div', 'rsd');
    const header = el('header', 'rsd-header');
    const title = el('h1', null, 'rigstream dashboard');
    const source = el('span', 'rsd-source');
    const badge = el('span', 'rsd-live');
    badge.hidden = true;
    const status = el('span', 'rsd-status');
    const link = el('a', 'rsd-3d', 'open in 3D');
    link.hidden = this.options.viewerUrl === null;
    header.append(title, source, badge, status, link);
    const errors = el('ul', 'rsd-errors');
    errors.setAttribute('role', 'alert');
    errors.hidden = true;

    const main = el('div', 'rsd-main');
    const pitchBox = el('div', 'rsd-pitch');
    const canvas = el('canvas');
    canvas.setAttribute('aria-label', 'pitch from above: click a player to select it');
    pitchBox.append(canvas);
    const side = el('aside', 'rsd-side');
    const tableTitle = el('h2', null, 'players');
    const figuresAt = el('span', 'rsd-figures-at');
    tableTitle.append(figuresAt);
    const table = el('table', 'rsd-table');
    const teamsTitle = el('h2', null, 'team shape');
    const teams = el('table', 'rsd-teams');
    side.append(tableTitle, table, teamsTitle, teams);
    main.append(pitchBox, side);

    const chartBox = el('section', 'rsd-chart');
    const chartTitle = el('h2', null, 'speed (selected players; shift-click to add)');
    const chartArea = el('div', 'rsd-chart-area');
    chartBox.append(chartTitle, chartArea);

    const controls = el('footer', 'rsd-controls');
    const play = el('button', 'rsd-play', '▶');
    play.title = 'Play/pause (space)';
    const seek = el('input', 'rsd-seek');
    Object.assign(seek, { type: 'range', min: 0, max: 0, step: 1, value: 0 });
    seek.setAttribute('aria-label', 'seek');
    const time = el('span', 'rsd-time', '0:00');
    const speed = el('select', 'rsd-speed');
    for (const s of SPEEDS) speed.append(new Option(`${s}×`, String(s), s === 1, s === 1));
    const live = el('button', 'rsd-golive', 'go live');
    live.hidden = true;
    const heatmap = el('select', 'rsd-heatmap');
    heatmap.append(new Option('no heatmap', ''));
    heatmap.title = 'heatmap overlay (everything received so far)';
    const labels = el('label', 'rsd-labels');
    const labelsBox = el('input');
    labelsBox.type = 'checkbox';
    labelsBox.checked = this.options.labels;
    labels.append(labelsBox, ' labels');
    const progress = el('span', 'rsd-progress');
    controls.append(play, seek, time, speed, live, heatmap, labels, progress);

    root.append(header, errors, main, chartBox, controls);
    this.container.replaceChildren(root);

    this._ui = { root, source, badge, status, link, errors, canvas, figuresAt, teams, play, seek, time, speed, live, heatmap, labelsBox, progress };
    this._pitch = new PitchView(canvas, this.pitchSize);
    this._table = new RigTable(table, (id, additive) => this.select(id, additive));
    this._chart = new SpeedChart(chartArea, { height: 180 });

    play.addEventListener('click', () => (this.playing ? this.pause() : this.play()));
    seek.addEventListener('input', () => { this.pause(); this.seek(Number(seek.value)); });
    speed.addEventListener('change', () => this.setSpeed(Number(speed.value)));
    live.addEventListener('click', () => this.goLive());
    heatmap.addEventListener('change', () => this.setHeatmap(heatmap.value));
    labelsBox.addEventListener('change', () => { this.options.labels = labelsBox.checked; this._render(false); });
    canvas.addEventListener('click', (e) => {
      const rect = canvas.getBoundingClientRect();
      const dpr = globalThis.devicePixelRatio || 1;
      const id = this._pitch.pick(this._positions ?? new Map(), (e.clientX - rect.left) * dpr, (e.clientY - rect.top) * dpr, 14 * dpr);
      if (id) this.select(id, e.shiftKey || e.ctrlKey || e.metaKey);
    });
    root.tabIndex = -1;
    root.addEventListener('keydown', (e) => {
      if (e.key === ' ' && e.target === root) { e.preventDefault(); play.click(); }
    });
  }

  _defaultMetricsOptions() {
    const margin = 10, { length, width } = this.pitchSize;
    return { heatmapCell: 2, heatmapBounds: [-length / 2 - margin, -width / 2 - margin, length / 2 + margin, width / 2 + margin] };
  }

  // --- playback

  _startLoop() {
    this._last = performance.now();
    const tick = (now) => {
      const dt = Math.min(0.25, (now - this._last) / 1000);
      this._last = now;
      this._advance(dt);
      this._render(false);
      this._raf = requestAnimationFrame(tick);
    };
    this._raf = requestAnimationFrame(tick);
  }

  _advance(dt) {
    const feed = this.feed;
    if (!feed || feed.startFrame === null) return;
    if (feed.live) {
      if (this.liveState.mode === 'recorded') this.frame = this._liveStart();
      this._updateLive();
    } else {
      this.liveState = { live: false, mode: feed.complete ? 'recorded' : 'loading', latency: 0, rate: 1 };
    }
    if (this.playing) this.frame += dt * feed.fps * this.speed * (feed.live ? this.liveState.rate : 1);
    const end = feed.endFrame;
    if (this.frame >= end) {
      this.frame = end;
      if (!feed.live && feed.complete) this.pause();   // the end of a recorded match
    }
    if (this.frame < feed.startFrame) this.frame = feed.startFrame;
  }

  _targetLatency() {
    return this.feed.liveTargetLatency();
  }

  // The newest frame there is, extrapolated by at most one segment since the last one arrived.
  _liveEdge() {
    const feed = this.feed;
    return extrapolatedEdge(feed.endFrame, feed.segmentSeconds() * feed.fps, (performance.now() - feed.liveEdgeTime) / 1000, feed.fps);
  }

  _liveStart() {
    return Math.max(this.feed.startFrame, this._liveEdge() - this._targetLatency() * this.feed.fps);
  }

  _updateLive() {
    const feed = this.feed, target = this._targetLatency();
    const latency = (this._liveEdge() - this.frame) / feed.fps;
    const buffered = (feed.endFrame - this.frame) / feed.fps;
    const { rate, mode } = liveControl(latency, buffered, target, feed.stalled, feed.fps);
    if (mode === 'jumped') this.frame = this._liveStart();
    this.liveState = { live: true, mode: feed.stalled ? 'stalled' : mode, latency, rate };
  }

  // --- drawing

  _onSegment() {
    const feed = this.feed;
    if (this.frame === 0 && feed.segments.length === 1) this.frame = feed.startFrame;
    this._syncRigChoices();
  }

  _onProgress() {
    const feed = this.feed;
    this._ui.progress.textContent = feed.complete || feed.live ? '' : `loading ${feed.loadedCount}/${feed.totalCount}`;
    if (feed.complete && feed.segments.length === 0) this._setStatus('nothing could be decoded: see the errors above');
  }

  _render(force) {
    const feed = this.feed;
    if (!feed || feed.startFrame === null) return;
    const frame = this.frame;
    const positions = feed.positionsAt(frame);
    this._positions = positions;
    const info = feed.rigInfo;
    const figures = feed.figuresAt(Math.floor(frame + 1e-6));
    const changed = force || figures?.frame !== this._figures?.frame || (figures && this._figures && figures.rigs.length !== this._figures.rigs.length);
    this._figures = figures;
    if (changed) this._renderFigures(figures);
    this._pitch.fit(positions);
    const trails = new Map();
    if (this.options.trailSeconds > 0) for (const id of positions.keys()) trails.set(id, feed.trail(id, frame, this.options.trailSeconds));
    this._pitch.draw({ positions, info, trails, hulls: this._hulls(positions, figures), heatmap: this._currentHeatmap(), selected: this.selected, labels: this.options.labels });
    this._syncControls();
  }

  _renderFigures(figures) {
    const feed = this.feed;
    const rigs = figures?.rigs ?? [];
    this._table.update(rigs, this.selected);
    this._ui.figuresAt.textContent = figures ? ` as of ${clock(figures.frame / feed.fps)}` : '';
    this._renderTeams(figures?.teams ?? []);
    const ids = [...this.selected].filter((id) => feed.rigInfo.has(id));
    this._chart.update(ids, feed.speedSeries(ids, figures ? figures.frame : -1), feed.rigInfo);
    this.dispatchEvent(new Event('figures'));
  }

  _renderTeams(teams) {
    const table = this._ui.teams;
    table.replaceChildren();
    const head = table.createTHead().insertRow();
    for (const h of ['team', 'players', 'width (m)', 'depth (m)', 'to centroid (m)']) head.append(el('th', null, h));
    const body = table.createTBody();
    for (const t of teams) {
      const tr = body.insertRow();
      for (const v of [t.id, t.players, t.width.toFixed(1), t.depth.toFixed(1), t.meanDistance.toFixed(1)]) tr.insertCell().textContent = String(v);
    }
  }

  _hulls(positions, figures) {
    const byTeam = new Map();
    for (const [id, p] of positions) {
      const info = this.feed.rigInfo.get(id);
      if (!info || !info.team || info.type === 'ball') continue;
      if (!byTeam.has(info.team)) byTeam.set(info.team, []);
      byTeam.get(info.team).push(p);
    }
    return [...byTeam].map(([team, points]) => {
      const t = figures?.teams.find((x) => x.id === team);
      return { team, points: convexHull(points), centroid: t && t.players > 0 ? [t.centroidX, t.centroidZ] : null };
    });
  }

  // The heatmap is of everything ingested: refreshed when a segment arrives, not every frame.
  _currentHeatmap() {
    if (!this.heatmapTarget) return null;
    if (this._heatmapSegments !== this.feed.segments.length) {
      this._heatmap = this.feed.heatmap(this.heatmapTarget);
      this._heatmapSegments = this.feed.segments.length;
    }
    return this._heatmap;
  }

  _syncControls() {
    const ui = this._ui, feed = this.feed;
    ui.play.textContent = this.playing ? '❚❚' : '▶';
    ui.play.setAttribute('aria-label', this.playing ? 'pause' : 'play');
    if (!feed || feed.startFrame === null) return;
    ui.seek.min = String(feed.startFrame);
    ui.seek.max = String(feed.endFrame);
    if (document.activeElement !== ui.seek) ui.seek.value = String(Math.round(this.frame));
    ui.time.textContent = `${clock(this.frame / feed.fps)} / ${clock(feed.endFrame / feed.fps)}`;
    ui.speed.value = String(this.speed);
    const s = this.liveState;
    ui.badge.hidden = !feed.live && !this._wasLive;
    if (feed.live) {
      this._wasLive = true;
      ui.badge.className = `rsd-live ${s.mode}`;
      ui.badge.textContent = s.mode === 'stalled' ? `LIVE: source not updating (${Math.round((performance.now() - feed.liveEdgeTime) / 1000)} s)`
        : `LIVE ${s.latency.toFixed(1)} s behind${s.mode === 'live' ? '' : ` (${s.mode})`}`;
    } else if (this._wasLive) {
      ui.badge.className = 'rsd-live ended';
      ui.badge.textContent = 'ENDED';
    }
    ui.live.hidden = !feed.live;
    this._setStatus(feed.segments.length ? '' : 'waiting for the first segment…');
  }

  _syncRigChoices() {
    const select = this._ui.heatmap, feed = this.feed;
    const want = ['', ...feed.teamIds.map((t) => `team:${t}`), ...feed.rigIds];
    const have = [...select.options].map((o) => (o.dataset.kind === 'team' ? `team:${o.value}` : o.value));
    if (want.join('\n') === have.join('\n')) return;
    const current = select.value;
    select.replaceChildren(new Option('no heatmap', ''));
    for (const t of feed.teamIds) { const o = new Option(`heatmap: team ${t}`, t); o.dataset.kind = 'team'; select.append(o); }
    for (const id of feed.rigIds) select.append(new Option(`heatmap: ${id}`, id));
    select.value = current;
  }

  _syncLink() {
    const link = this._ui.link;
    if (this.options.viewerUrl === null || !this.src) return;
    const url = new URL(this.options.viewerUrl, globalThis.location?.href);
    url.searchParams.set('src', this.src);
    const [first] = this.selected;
    if (first) url.searchParams.set('follow', first); else url.searchParams.delete('follow');
    link.href = url.pathname + url.search;
    link.textContent = first ? `follow ${first} in 3D` : 'open in 3D';
  }

  _setStatus(text) {
    if (this._ui.status.textContent !== text) this._ui.status.textContent = text;
  }

  _error(error) {
    const message = error?.message ?? String(error);
    this.errors.set(message, (this.errors.get(message) ?? 0) + 1);
    if (this.errors.size > MAX_ERROR_LINES) this.errors.delete(this.errors.keys().next().value);
    this._renderErrors();
    this.dispatchEvent(new CustomEvent('error', { detail: { error } }));
  }

  _renderErrors() {
    const list = this._ui.errors;
    list.replaceChildren(...[...this.errors].map(([message, count]) => el('li', null, count > 1 ? `${message} (×${count})` : message)));
    list.hidden = this.errors.size === 0;
  }
}

function el(tag, className, text) {
  const node = document.createElement(tag);
  if (className) node.className = className;
  if (text !== undefined) node.textContent = text;
  return node;
}

function clock(seconds) {
  const s = Math.max(0, Math.floor(seconds));
  const h = Math.floor(s / 3600), m = Math.floor((s % 3600) / 60), r = s % 60;
  return h ? `${h}:${String(m).padStart(2, '0')}:${String(r).padStart(2, '0')}` : `${m}:${String(r).padStart(2, '0')}`;
}
