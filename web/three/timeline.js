// SegmentTimeline: the segments of one source (a single segment or a manifest, recorded or live)
// on an absolute frame axis. It fetches and decodes segments ahead of the playhead, keeps a bounded
// LRU cache of decoded segments, answers "which data does rig R have at frame F", and for live
// manifests follows the growing list (polling plus an optional Server-Sent Events push channel).
// Sampling reads only cached, fully decoded segments, so a late, missing or corrupt segment can
// leave a gap but never corrupts other frames.
import { fetchBytes } from './fetch.js';
import { defaultTargetLatency, liveRetryDelays } from './live.js';
import { parseManifest, ManifestError, sniffManifest, newestFrame, restartReason } from './manifest.js';

const MAX_LIVE_ENTRIES = 3600; // entries kept behind a live playhead (an hour of 1 s segments)
// At most this many entries are looked at for one frame (entriesAt scans that far back, so that a
// lookup stays O(log n)); with a small cache, one less than the cache holds, so that they all fit.
const MAX_OVERLAP = 8;
const MAX_RIG_ERRORS_REPORTED = 64; // per segment: a segment of 10 000 broken rigs is one summary more
const MAX_POLL_BACKOFF_SECONDS = 4; // failed manifest polls back off up to this (a restarted server is found soon)

export class SegmentTimeline extends EventTarget {
  /**
   * @param loader a RigLoader (decodes segments)
   * @param options {maxCachedSegments = 16, aheadSeconds = 4, behindSeconds = 1,
   *   concurrency = 2, liveRetries = 4 (at most; see retrySchedule), retrySeconds (live: total
   *   time a 404 segment is retried; default half the target latency), targetLatency (the
   *   player's, overriding the manifest's), pollSeconds (live; default half a segment), push = true,
   *   releaseSegments = true (segments leaving the cache go back to the loader's decoder, so
   *   later copies reuse their memory; false: they are left to the collector, for callers that
   *   keep segments from 'segmentloaded')}
   */
  constructor(loader, options = {}) {
    super();
    this.loader = loader;
    this.maxCachedSegments = Math.max(2, options.maxCachedSegments ?? 16);
    this.aheadSeconds = options.aheadSeconds ?? 4;
    this.behindSeconds = options.behindSeconds ?? 1;
    this.concurrency = Math.max(1, options.concurrency ?? 2);
    this.liveRetries = options.liveRetries ?? 4;
    this.retrySeconds = options.retrySeconds ?? null;
    this.targetLatencyOption = options.targetLatency ?? null;
    this.maxOverlap = Math.min(MAX_OVERLAP, this.maxCachedSegments - 1);
    this.pollSeconds = options.pollSeconds ?? null;
    this.usePush = options.push !== false;
    this.releaseSegments = options.releaseSegments !== false;
    this.entries = [];
    this.fps = 30;
    this.type = 'recorded';
    this.live = false;
    this.endList = true;
    this.targetLatency = null;
    this.url = null;
    this.liveEdgeTime = 0;
    this._byUrl = new Map();
    this._frameEntries = [];   // scratch of forEachRigAt and lookup (no allocation per frame)
    this._lookupEntries = [];
    this._pollTimer = null;
    this._eventSource = null;
    this._closed = false;
    this._lastFrame = 0;
    this.streamId = null;          // the manifest's `stream` identity, when it has one
    this.pushConnected = false;
    this._manifestEndFrame = null; // newest frame the last manifest listed (restart detection)
    this._revalidate = false;      // after a restart, segment names may be reused: bypass HTTP caches
    this._basePollSeconds = 1;
    this._pollFailures = 0;
    this._nextRefreshAt = 0;
  }

  /** Opens a segment or manifest URL. Resolves once the source is known (for a single segment:
   *  decoded). Rejects with RigLoadError / ManifestError when it cannot be used at all. */
  async open(url) {
    this.url = new URL(url, globalThis.location ? globalThis.location.href : undefined).href;
    const bytes = await fetchBytes(this.url, { who: 'SegmentTimeline', init: { cache: 'no-cache' }, maxBytes: this.loader.maxSegmentBytes });
    const json = sniffManifest(bytes);
    if (json) {
      this._applyManifest(parseManifest(json, this.url), true);
      if (this.live) this._startLive();
      return { kind: 'manifest', type: this.type };
    }
    const segment = await this.loader.parseAsync(bytes);
    const entry = this._addEntry({ url: this.url, startFrame: segment.startFrame, endFrame: segment.endFrame });
    this._setReady(entry, segment);
    this.fps = segment.fps > 0 ? segment.fps : 30;
    return { kind: 'segment', type: 'recorded' };
  }

  /** First and last frame of the whole source (null when empty). */
  get startFrame() { return this.entries.length ? this.entries[0].startFrame : null; }
  get endFrame() {
    let end = null;
    for (let i = 0; i < this.entries.length; i++) if (end === null || this.entries[i].endFrame > end) end = this.entries[i].endFrame;
    return end;
  }

  /** Number of decoded segments held in memory (bounded by maxCachedSegments). */
  get cachedCount() { return this.entries.filter((e) => e.status === 'ready').length; }

  /** Merged frame ranges of the decoded segments: [[start, end], ...]. */
  bufferedRanges() {
    const out = [];
    for (const e of this.entries) {
      if (e.status !== 'ready') continue;
      const last = out[out.length - 1];
      if (last && e.startFrame <= last[1] + 1) last[1] = Math.max(last[1], e.endFrame);
      else out.push([e.startFrame, e.endFrame]);
    }
    return out;
  }

  /** Entries whose frame range contains `frame`, oldest first. */
  entriesAt(frame) {
    const out = [];
    this._entriesInto(frame, out);
    return out;
  }

  // entriesAt into the first n places of the scratch array `out` (n returned; the rest is stale):
  // nothing is allocated once the scratch holds maxOverlap entries.
  _entriesInto(frame, out) {
    const list = this.entries;
    let lo = 0, hi = list.length - 1, last = -1;
    while (lo <= hi) {                       // last entry with startFrame <= frame
      const mid = (lo + hi) >> 1;
      if (list[mid].startFrame <= frame) { last = mid; lo = mid + 1; } else hi = mid - 1;
    }
    let n = 0;
    for (let i = last; i >= 0 && last - i < this.maxOverlap; i--) if (list[i].endFrame >= frame) out[n++] = list[i];
    for (let a = 0, b = n - 1; a < b; a++, b--) { const e = out[a]; out[a] = out[b]; out[b] = e; }
    return n;
  }

  /** Where rig `id` has data at integer `frame`: {rig, index} from a decoded segment (written
   *  into `out` when given: no allocation), else null. */
  lookup(id, frame, out = {}) {
    const entries = this._lookupEntries, n = this._entriesInto(frame, entries);
    for (let i = 0; i < n; i++) {
      const hit = readyRigAt(entries[i], id, frame);
      if (!hit) continue;
      entries[i].lastUsed = performance.now();
      out.rig = hit;
      out.index = frame - hit.startFrame;
      return out;
    }
    return null;
  }

  /** Calls visit(rig, index) for every rig with data at integer `frame`, each id once (from the
   *  oldest segment holding it, as rigsAt does), allocating nothing: the player's frame loop. */
  forEachRigAt(frame, visit) {
    const entries = this._frameEntries, n = this._entriesInto(frame, entries);
    const now = performance.now();
    for (let e = 0; e < n; e++) {
      const entry = entries[e];
      if (entry.status !== 'ready') continue;
      entry.lastUsed = now;
      const rigs = entry.rigList;
      for (let r = 0; r < rigs.length; r++) {
        const rig = rigs[r];
        if (frame < rig.startFrame || frame > rig.endFrame || heldEarlier(entries, e, rig.id, frame)) continue;
        visit(rig, frame - rig.startFrame);
      }
    }
  }

  /** Every rig with data at integer `frame`: Map id -> {rig, index}. */
  rigsAt(frame) {
    const out = new Map();
    this.forEachRigAt(frame, (rig, index) => out.set(rig.id, { rig, index }));
    return out;
  }

  /** First frame after `frame` where a segment that has not failed starts (null: none listed). */
  nextPlayableStart(frame) {
    const list = this.entries;
    let lo = 0, hi = list.length;
    while (lo < hi) {                        // first entry with startFrame > frame
      const mid = (lo + hi) >> 1;
      if (list[mid].startFrame > frame) hi = mid; else lo = mid + 1;
    }
    for (let i = lo; i < list.length; i++) if (list[i].status !== 'error' && !list[i].shadowed) return list[i].startFrame;
    return null;
  }

  /** Ids of the rigs in any decoded segment. */
  cachedRigIds() {
    const ids = new Set();
    for (const e of this.entries) if (e.status === 'ready') for (const id of e.rigs.keys()) ids.add(id);
    return ids;
  }

  /** Is every segment that covers `frame` settled (decoded, failed or absent)? */
  isSettled(frame) {
    const entries = this._lookupEntries, n = this._entriesInto(frame, entries);
    for (let i = 0; i < n; i++) if (entries[i].status !== 'ready' && entries[i].status !== 'error') return false;
    return true;
  }

  /** Resolves when the segments covering `frame` are settled (loads them first). */
  async ensure(frame) {
    this.update(frame);
    while (!this._closed && !this.isSettled(frame)) {
      await new Promise((resolve) => this.addEventListener('settled', resolve, { once: true }));
      this.update(frame);
    }
  }

  /** Prefetches around the playhead and evicts what is no longer needed. Call once per frame. */
  update(frame) {
    this._lastFrame = frame;
    const from = frame - (this.live ? 0 : this.behindSeconds) * this.fps; // live never seeks back
    const to = frame + this.aheadSeconds * this.fps;
    const now = performance.now();
    // Called every frame: nothing is allocated unless an entry in the window is waiting to load.
    let loading = 0, waiting = false;
    for (let i = 0; i < this.entries.length; i++) {
      const e = this.entries[i];
      if (e.status === 'loading') loading++;
      else if (e.status === 'idle' && e.retryAt <= now && !e.shadowed && e.endFrame >= from && e.startFrame <= to) waiting = true;
    }
    if (waiting && loading < this.concurrency) this._loadWindow(frame, from, to, now, loading);
    if (this.live) this._trimLiveEntries(from);
  }

  // Starts loads of the most needed idle entries of [from, to], up to the concurrency.
  _loadWindow(frame, from, to, now, loading) {
    for (const e of this._windowEntries(frame, from, to)) {
      if (loading >= this.concurrency) break;
      if (e.status !== 'idle' || e.retryAt > now) continue;
      if (!this._makeRoom(from, to, frame, e)) break;
      loading++;
      this._load(e);
    }
  }

  /** Stops polling and push, forgets cached segments. */
  close() {
    this._closed = true;
    this._stopLive();
    for (const e of this.entries) this._forgetSegment(e);
    this.dispatchEvent(new Event('settled'));
  }

  // --- internals

  // Entries intersecting [from, to] that can be played (not shadowed), most needed first.
  _windowEntries(frame, from, to) {
    const rank = this._ranker(frame);
    return this.entries.filter((e) => !e.shadowed && e.endFrame >= from && e.startFrame <= to)
      .sort((a, b) => rank(a) - rank(b));
  }

  // How much an entry is needed at `frame` (lower: more): 0 for those entriesAt(frame) uses,
  // else its distance, at least 0.25 (an entry covering the frame that entriesAt does not use
  // must never keep a used one out of the cache).
  _ranker(frame) {
    const used = new Set(this.entriesAt(frame));
    return (entry) => (used.has(entry) ? 0 : Math.max(0.25, distance(entry, frame)));
  }

  // Keeps ready + loading below the cache bound before `candidate` loads: evicts the least
  // recently used segment outside the window, else the decoded segment least needed at the
  // playhead if it is less needed than the candidate. False when everything cached is more needed.
  // The entries used at one frame (at most maxOverlap < maxCachedSegments) always fit.
  _makeRoom(from, to, frame, candidate) {
    const held = this.entries.filter((e) => e.status === 'ready' || e.status === 'loading');
    if (held.length < this.maxCachedSegments) return true;
    const ready = held.filter((e) => e.status === 'ready');
    const outside = ready.filter((e) => e.endFrame < from || e.startFrame > to).sort((a, b) => a.lastUsed - b.lastUsed);
    let victim = outside[0];
    if (!victim) {
      const rank = this._ranker(frame);
      const farthest = ready.sort((a, b) => rank(b) - rank(a))[0];
      if (farthest && rank(farthest) > rank(candidate)) victim = farthest;
    }
    if (!victim) return false;
    this._evict(victim);
    return true;
  }

  _evict(entry) {
    entry.status = 'idle';
    this._forgetSegment(entry);
    this.dispatchEvent(new CustomEvent('evicted', { detail: { url: entry.url } }));
    this.dispatchEvent(new Event('buffered'));
  }

  async _load(entry) {
    entry.status = 'loading';
    const init = this._revalidate ? { cache: 'no-cache' } : undefined;
    try {
      const segment = await this.loader.loadAsync(entry.url, (event) => {
        this.dispatchEvent(new CustomEvent('progress', { detail: { url: entry.url, loaded: event.loaded, total: event.total } }));
      }, init);
      if (this._closed || !this._isCurrent(entry)) {  // closed or restarted meanwhile: never cached
        this._releaseSegment(segment);
        return;
      }
      this._setReady(entry, segment);
    } catch (err) {
      if (this._closed || !this._isCurrent(entry)) return;
      const delay = this.live && err && err.code === 'HTTP_404' ? this.retrySchedule()[entry.retries] : undefined;
      if (delay !== undefined) {            // announced before it was uploaded: try again soon
        entry.retries++;
        entry.status = 'idle';
        entry.retryAt = performance.now() + delay * 1000;
        setTimeout(() => { if (!this._closed) this.update(this._lastFrame); }, delay * 1000 + 10);
      } else {
        entry.status = 'error';
        entry.error = err;
        this.dispatchEvent(new CustomEvent('segmenterror', { detail: { url: entry.url, startFrame: entry.startFrame, endFrame: entry.endFrame, error: err } }));
      }
    }
    this.dispatchEvent(new Event('settled'));
  }

  /** Seconds between the retries of a live segment that answers 404 (announced before its
   *  upload completed): growing steps whose sum stays within `retrySeconds` (default half the
   *  target latency; the last step is cut to end there), at most `liveRetries` of them. After
   *  the last one the segment is a gap, reported once, and playback goes on with the next. */
  retrySchedule() {
    return liveRetryDelays(this.retrySeconds ?? this.liveTargetLatency() / 2, this.liveRetries);
  }

  /** Seconds a live player stays behind the live edge: the `targetLatency` option, else the
   *  manifest's, else three segment durations (at least 1 s). */
  liveTargetLatency() {
    return this.targetLatencyOption || this.targetLatency || defaultTargetLatency(this.segmentSeconds());
  }

  /** Duration of the newest segment (1 s when there is none). */
  segmentSeconds() {
    const last = this.entries[this.entries.length - 1];
    return last ? (last.endFrame - last.startFrame + 1) / this.fps : 1;
  }

  // A segment leaves the cache: its arrays go back to the decoder, whose next results reuse the
  // buffer (writing into memory already in use costs less than into new memory).
  _forgetSegment(entry) {
    this._releaseSegment(entry.segment);
    entry.segment = null;
    entry.rigs = new Map();
    entry.rigList = [];
  }

  // A loader of one's own needs no release(); with releaseSegments false nothing is handed back.
  _releaseSegment(segment) {
    if (segment && this.releaseSegments && typeof this.loader.release === 'function') this.loader.release(segment);
  }

  // False for an entry a restart has dropped while it was loading.
  _isCurrent(entry) {
    return this._byUrl.get(entry.url) === entry;
  }

  _setReady(entry, segment) {
    entry.status = 'ready';
    entry.segment = segment;
    entry.rigs = new Map();
    for (const rig of segment.rigs) if (!entry.rigs.has(rig.id)) entry.rigs.set(rig.id, rig);
    entry.rigList = [...entry.rigs.values()];
    entry.lastUsed = performance.now();
    if (!this._fpsFromManifest && segment.fps > 0) this.fps = segment.fps;
    this.dispatchEvent(new CustomEvent('segmentloaded', { detail: { url: entry.url, segment } }));
    this._reportRigErrors(entry, segment);
    this.dispatchEvent(new Event('buffered'));
  }

  // A segment decoded in part (the decoder's partial mode, the loader's default) lists its broken
  // rigs in `errors` ({id, code, path, message}): one 'rigerror' event each, once per segment URL
  // (not again after an eviction).
  // The segment's other rigs play.
  _reportRigErrors(entry, segment) {
    if (entry.rigErrorsReported || !Array.isArray(segment.errors) || !segment.errors.length) return;
    entry.rigErrorsReported = true;
    const where = { url: entry.url, startFrame: entry.startFrame, endFrame: entry.endFrame };
    for (const problem of segment.errors.slice(0, MAX_RIG_ERRORS_REPORTED)) {
      const p = problem && typeof problem === 'object' ? problem : {};
      const detail = { ...where, id: p.id === undefined || p.id === null ? null : String(p.id),
        path: String(p.path ?? ''), code: String(p.code ?? 'INTERNAL'), message: String(p.message ?? problem) };
      this.dispatchEvent(new CustomEvent('rigerror', { detail }));
    }
    const more = segment.errors.length - MAX_RIG_ERRORS_REPORTED;
    if (more > 0) {
      this.dispatchEvent(new CustomEvent('rigerror', { detail: { ...where, id: null, path: '', code: 'TOO_MANY_ERRORS',
        message: `${more} more broken rigs in this segment not listed` } }));
    }
  }

  _addEntry({ url, startFrame, endFrame }) {
    let entry = this._byUrl.get(url);
    if (entry) return entry;
    entry = { url, startFrame, endFrame, status: 'idle', segment: null, rigs: new Map(), rigList: [], error: null, lastUsed: 0, retries: 0, retryAt: 0, shadowed: false };
    this._byUrl.set(url, entry);
    const list = this.entries;
    let i = list.length;
    while (i > 0 && list[i - 1].startFrame > startFrame) i--;  // manifests arrive sorted: O(1)
    list.splice(i, 0, entry);
    return entry;
  }

  _applyManifest(m, first) {
    const before = this.endFrame;
    this.type = m.type;
    this.endList = m.endList;
    this.live = m.live;
    if (m.fps) { this.fps = m.fps; this._fpsFromManifest = true; }
    if (m.targetLatency) this.targetLatency = m.targetLatency;
    if (m.push) this.pushUrl = m.push;
    if (m.stream !== null) this.streamId = m.stream;
    if (m.segments.length) this._manifestEndFrame = newestFrame(m.segments);
    for (const s of m.segments) this._addEntry(s);
    for (const p of m.problems) {
      this.dispatchEvent(new CustomEvent('manifesterror', { detail: { error: new ManifestError(p.path, p.message) } }));
    }
    this._markShadowed();
    if (first || this.endFrame !== before) {
      this.liveEdgeTime = performance.now();
      this.dispatchEvent(new Event('liveedge'));
      this.dispatchEvent(new Event('buffered'));
    }
  }

  // Entries that no frame's lookup reaches (maxOverlap or more entries with the same startFrame
  // are listed after them: entriesAt never scans back that far) are never fetched; reported once,
  // so that no limit is reached silently.
  _markShadowed() {
    const list = this.entries;
    let groupEnd = list.length - 1, newly = 0, frame = null;
    for (let i = list.length - 1; i >= 0; i--) {
      if (i < list.length - 1 && list[i].startFrame !== list[i + 1].startFrame) groupEnd = i;
      const shadowed = groupEnd - i >= this.maxOverlap;   // entriesAt(f) never scans back this far
      if (shadowed && !list[i].shadowed) { newly++; frame = list[i].startFrame; }
      list[i].shadowed = shadowed;
    }
    if (!newly) return;
    const k = this.maxOverlap;
    this.dispatchEvent(new CustomEvent('manifesterror', { detail: { error: new ManifestError('segments',
      `${newly} segment${newly > 1 ? 's are' : ' is'} not played: more than ${k} segments cover frame ${frame} (at most ${k} are used per frame: the ones listed last)`) } }));
  }

  _startLive() {
    this._basePollSeconds = this.pollSeconds ?? Math.min(2, Math.max(0.25, this.segmentSeconds() / 2));
    const tick = async () => {
      await this.refresh();
      if (!this._closed && this.live) this._pollTimer = setTimeout(tick, this.pollDelaySeconds() * 1000);
    };
    this._pollTimer = setTimeout(tick, this._basePollSeconds * 1000);
    if (this.usePush && this.pushUrl && typeof EventSource !== 'undefined') {
      this._eventSource = new EventSource(this.pushUrl);
      this._eventSource.addEventListener('segment', () => this.pushRefresh());
      this.pushConnected = false;
      this._eventSource.onopen = () => { this.pushConnected = true; };
      this._eventSource.onerror = () => { this.pushConnected = false; };
    }
  }

  _stopLive() {
    clearTimeout(this._pollTimer);
    if (this._eventSource) this._eventSource.close();
    this._eventSource = null;
    this.pushConnected = false;
  }

  /** Seconds until the next manifest poll: the poll interval, doubled after each failed poll in a
   *  row up to max(4 s, the interval). */
  pollDelaySeconds() {
    const base = this._basePollSeconds;
    return Math.min(Math.max(base, MAX_POLL_BACKOFF_SECONDS), base * 2 ** Math.min(this._pollFailures, 16));
  }

  /** A push event: refreshes now, unless failed polls are backing off. */
  pushRefresh() {
    if (performance.now() >= this._nextRefreshAt) this.refresh();
  }

  /** Re-reads a live manifest (called by polling and push). A manifest whose frames moved back,
   *  whose `stream` changed or that lists a known segment with other frames is a restarted
   *  stream: the timeline starts over with it ('restart' event). */
  async refresh() {
    if (this._closed || this._refreshing) return;
    this._refreshing = true;
    try {
      const bytes = await fetchBytes(this.url, { who: 'SegmentTimeline', init: { cache: 'no-store' }, maxBytes: this.loader.maxSegmentBytes });
      const json = sniffManifest(bytes);
      if (!json) throw new ManifestError('$', 'live manifest is no longer a manifest');
      const m = parseManifest(json, this.url);
      if (this._closed) return;
      const reason = this.live ? this._restartReason(m) : null;
      if (reason) this._restart(m, reason); else this._applyManifest(m, false);
      this._pollFailures = 0;
      this._nextRefreshAt = 0;
      if (!this.live) {
        this._stopLive();
        this.dispatchEvent(new Event('ended'));
      }
    } catch (err) {
      this._pollFailures++;
      this._nextRefreshAt = performance.now() + this.pollDelaySeconds() * 1000;
      this.dispatchEvent(new CustomEvent('manifesterror', { detail: { error: err } }));
    } finally {
      this._refreshing = false;
    }
    this.update(this._lastFrame);
  }

  // Why manifest `m` is a new stream rather than the next state of this one (null: it is not):
  // the rule of manifest.js, against what this timeline knows.
  _restartReason(m) {
    return restartReason({ streamId: this.streamId, endFrame: this._manifestEndFrame,
      rangeOf: (url) => this._byUrl.get(url) ?? null }, m);
  }

  // Forgets the old stream (entries, decoded segments) and opens `m` as a new one. Its segments
  // may reuse the old names, which caches hold as immutable: from now on they are revalidated.
  _restart(m, reason) {
    const previousEndFrame = this._manifestEndFrame;
    for (const e of this.entries) this._forgetSegment(e);
    this.entries = [];
    this._byUrl.clear();
    this._manifestEndFrame = null;
    this._revalidate = true;
    this._applyManifest(m, true);
    this.dispatchEvent(new CustomEvent('restart', { detail: { reason, previousEndFrame } }));
    this.dispatchEvent(new CustomEvent('evicted', { detail: { url: null } }));
  }

  // A live session must not grow without bound: forget entries far behind the playhead.
  _trimLiveEntries(from) {
    let drop = 0;
    while (this.entries.length - drop > MAX_LIVE_ENTRIES && this.entries[drop].endFrame < from) drop++;
    if (!drop) return;
    for (const e of this.entries.splice(0, drop)) {
      this._byUrl.delete(e.url);
      this._forgetSegment(e);
    }
  }
}

// How far a segment is from the playhead, for load order and eviction: frames behind count
// four times (playback moves forward; behind is only kept for small backward seeks).
function distance(entry, frame) {
  if (frame < entry.startFrame) return entry.startFrame - frame + 0.5;
  if (frame > entry.endFrame) return 4 * (frame - entry.endFrame) + 1;
  return 0;
}

// Rig `id` of a ready entry when it has data at `frame`, else null.
function readyRigAt(entry, id, frame) {
  if (entry.status !== 'ready') return null;
  const rig = entry.rigs.get(id);
  return rig && frame >= rig.startFrame && frame <= rig.endFrame ? rig : null;
}

// Does an entry before entries[e] hold rig `id` at `frame` (it then wins)?
function heldEarlier(entries, e, id, frame) {
  for (let k = 0; k < e; k++) if (readyRigAt(entries[k], id, frame)) return true;
  return false;
}
