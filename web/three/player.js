// RigPlayer: plays a SegmentTimeline into a three.js scene. The pose at any time is a pure
// function of the playhead (sampled from decoded segments: quaternion slerp with the double-cover
// fix, position lerp), so seeking, joins between segments, late and missing segments never leave
// stale state behind. Live sources are followed at a target latency with a jitter buffer and
// catch-up.
import * as THREE from 'three';
import { RigLoader, RigLoadError } from './loader.js';
import { SegmentTimeline } from './timeline.js';
import { createRigModel } from './models.js';
import { HumanoidBatch } from './humanoid-batch.js';
import { isHumanoidRig } from './skeleton.js';
import { samplePair, createPose } from 'rigstream';
import { liveControl, extrapolatedEdge } from './live.js';

export { liveControl };  // its home is live.js (no three.js there: the dashboard paces with it)

export class RigPlayer extends EventTarget {
  /**
   * @param options {
   *   parent: THREE.Object3D the rigs are added to (default: this.object, a Group you add yourself),
   *   loader: RigLoader (default: a new one, made with the options below),
   *   decoder: a rigstream decoder or worker pool for that loader (RigLoader#setDecoder),
   *   worker, workers, limits, wasmUrl, wasmBinary, workerUrl: RigLoader options,
   *   timeline: SegmentTimeline options,
   *   modelOptions(rig) -> {color} per rig, loop = true, speed = 1,
   *   targetLatency (seconds, live; default: the manifest's, else 3 segments' worth),
   *   staleSeconds (live: seconds without manifest progress before the source counts as
   *     stalled; default max(6, 3 segment durations)),
   *   maxRigs = 512 (rigs drawn at most; more are skipped with one 'riglimit' event) }
   */
  constructor(options = {}) {
    super();
    this.object = new THREE.Group();
    this.object.name = 'rigstream';
    this.parent = options.parent ?? this.object;
    this.loader = options.loader ?? new RigLoader(undefined, loaderOptions(options));
    this._ownsLoader = !options.loader;
    this.timelineOptions = options.timeline ?? {};
    this.modelOptions = options.modelOptions ?? (() => ({}));
    this.loop = options.loop ?? true;
    this.speed = options.speed ?? 1;
    this.targetLatencyOption = options.targetLatency ?? null;
    this.staleSecondsOption = options.staleSeconds ?? null;
    this.sourceStalled = false;  // live: the manifest has not grown for staleSeconds
    this.maxRigs = options.maxRigs ?? 512;
    this._rigLimitReported = false;
    this.frame = 0;
    this.playing = false;
    this.stalled = false;        // waiting for the segment at the playhead to arrive
    this.models = new Map();     // rig id -> model
    this.rigInfo = new Map();    // rig id -> {id, type, name}
    this.timeline = null;
    this.liveState = { live: false, latency: 0, buffered: 0, mode: 'off', rate: 1, stalledFor: 0 };
    this._poses = new Map();
    this._present = new Set();   // rigs with data at the playhead
    this._hidden = new Set();    // rigs the user switched off (still reported by state())
    this._humanoids = null;      // HumanoidBatch: every humanoid in one draw call (made on first use)
    // The frame loop allocates nothing: one visitor, one lookup result, a stamp per posed rig.
    this._frameStamp = 0;
    this._frameWhole = 0;        // floor(frame) and its fraction, once per pose pass
    this._frameFraction = 0;
    this._posedAt = new Map();   // rig id -> the _frameStamp it was last posed at
    this._posedCount = 0;
    this._presenceChanged = false;
    this._next = { rig: null, index: 0 };
    this._wrap = { frame: 0, ended: false };
    this._visitRig = (rig, index) => this._poseRig(rig, index);
    this._timeUpdate = new Event('timeupdate');
    this._inTimeUpdate = false;
  }

  /** The batch drawing every humanoid rig (one InstancedMesh, `humanoids.mesh`); null before the
   *  first humanoid. */
  get humanoids() { return this._humanoids; }

  /** Opens a segment or manifest URL and shows its first frame (live: the live edge minus the
   *  target latency, once that much is buffered). Resolves when the source is open. */
  async load(url) {
    this.closeSource();
    const timeline = new SegmentTimeline(this.loader, { targetLatency: this.targetLatencyOption, ...this.timelineOptions });
    this.timeline = timeline;
    this.sourceStalled = false;
    this.liveState = { live: false, latency: 0, buffered: 0, mode: 'off', rate: 1, stalledFor: 0 };
    timeline.addEventListener('ended', () => this._reportEnded());
    timeline.addEventListener('restart', () => this._followRestart());
    for (const type of ['segmenterror', 'manifesterror', 'rigerror', 'progress', 'buffered', 'ended', 'liveedge', 'restart']) {
      timeline.addEventListener(type, (e) => this.dispatchEvent(new CustomEvent(type, { detail: e.detail })));
    }
    timeline.addEventListener('segmentloaded', (e) => this._registerRigs(e.detail.segment));
    timeline.addEventListener('evicted', () => this._dropForgottenRigs());
    await timeline.open(url);
    if (this.timeline !== timeline) return;
    this.frame = timeline.live ? this._liveStartFrame() : (timeline.startFrame ?? 0);
    await timeline.ensure(Math.floor(this.frame));
    if (this.timeline !== timeline) return;
    if (!timeline.live) checkSomethingDecoded(timeline, url);
    this._apply();
  }

  /** First frame, last frame and rate of the source. */
  get startFrame() { return this.timeline ? this.timeline.startFrame : null; }
  get endFrame() { return this.timeline ? this.timeline.endFrame : null; }
  get fps() { return this.timeline ? this.timeline.fps : 30; }
  get isLive() { return !!(this.timeline && this.timeline.live); }

  play() { this.playing = true; this.dispatchEvent(new Event('play')); }
  pause() { this.playing = false; this.dispatchEvent(new Event('pause')); }
  setSpeed(speed) { if (Number.isFinite(speed) && speed >= 0 && speed <= 16) this.speed = speed; }

  /** Moves the playhead to absolute `frame` (clamped to the source) and resolves once the
   *  segments there are decoded (or failed) and the pose is applied. */
  async seek(frame) {
    if (!this.timeline || !Number.isFinite(frame)) return;
    this.frame = this._clamp(frame);
    const target = this.frame;
    await this.timeline.ensure(Math.floor(target));
    if (Math.ceil(target) !== Math.floor(target)) await this.timeline.ensure(Math.ceil(target));
    if (this.frame === target) this._apply();
  }

  /** Advances the playhead by `dt` seconds of wall time (when playing) and poses every rig.
   *  Call once per rendered frame. */
  update(dt) {
    if (!this.timeline) return;
    if (this.playing && dt > 0) {
      const rate = this.isLive ? this._liveRate() : 1;
      const wrapped = this._wrapped(this.frame + Math.min(dt, 1) * this.fps * this.speed * rate);
      const { ended } = wrapped;
      const next = this.isLive ? this._skipLiveGap(wrapped.frame) : wrapped.frame;
      // Jitter buffer: never play into a segment that is still on its way (a failed or absent
      // one is a gap and is played through); the playhead waits at the last decoded frame.
      this.stalled = !this.timeline.isSettled(Math.floor(next));
      if (this.stalled) this.timeline.update(Math.floor(next));
      else {
        this.frame = next;
        if (ended) { this.pause(); this.dispatchEvent(new Event('ended')); }
      }
    } else if (this.isLive) {
      this._updateLiveState();
    }
    if (this.liveState.mode === 'ended') this._updateEndedState();
    this.timeline.update(Math.floor(this.frame));
    this._apply();
  }

  /** Hides or shows rig `id` (it keeps being posed and reported by state()). */
  setRigHidden(id, hidden) {
    if (hidden) this._hidden.add(id); else this._hidden.delete(id);
    const model = this.models.get(id);
    if (model) model.object.visible = !hidden && this._present.has(id);
    if (this.timeline) this._apply();  // batched rigs are drawn by what the last pose pass wrote
  }

  /** Ids of the rigs that have data at the playhead. */
  presentRigs() { return [...this._present]; }

  /** {frame, playing, rigs: [{id, type, name, kind, joints: [[x,y,z], ...]}]} for the rigs that
   *  have data at the playhead, joints read from the scene graph (world space). */
  state() {
    const rigs = [];
    for (const id of this._present) {
      const model = this.models.get(id);
      if (!model) continue;
      const info = this.rigInfo.get(id);
      rigs.push({ id, type: info.type, name: info.name, kind: model.kind, joints: model.jointPositions() });
    }
    return { frame: this.frame, playing: this.playing, rigs };
  }

  /** Stops following the current source and removes its rigs. */
  closeSource() {
    if (this.timeline) this.timeline.close();
    this.timeline = null;
    for (const model of this.models.values()) model.dispose();
    this.models.clear();
    this.rigInfo.clear();
    this._poses.clear();
    this._posedAt.clear();
    this._present = new Set();
    if (this._humanoids) { this._humanoids.beginFrame(); this._humanoids.endFrame(); }
  }

  dispose() {
    this.closeSource();
    if (this._humanoids) this._humanoids.dispose();
    this._humanoids = null;
    if (this._ownsLoader) this.loader.dispose();
  }

  // --- internals

  _clamp(frame) {
    const start = this.startFrame ?? 0, end = this.endFrame ?? start;
    return Math.min(Math.max(frame, start), end);
  }

  // Where the playhead goes next: {frame, ended} (one reused object). Recorded sources loop or
  // end; live ones never pass their newest frame, and a live stream that has ended stops at its
  // end instead of looping.
  _wrapped(frame) {
    const start = this.startFrame, end = this.endFrame, out = this._wrap;
    out.frame = frame;
    out.ended = false;
    if (start === null || (!this.isLive && frame <= end)) return out;
    if (this.isLive) out.frame = Math.min(frame, end);
    else if (this.loop && end > start && this.timeline.type !== 'live') out.frame = start + ((frame - start) % (end - start + 1));
    else { out.frame = end; out.ended = true; }
    return out;
  }

  // Poses every rig that has data at the playhead; hides the others. One pass, no allocation:
  // each rig is sampled into its pose buffer and posed (a humanoid straight into the batch's
  // bone texture); the present set is rebuilt only when it changed.
  _apply() {
    this._frameStamp++;
    this._frameWhole = Math.floor(this.frame);
    this._frameFraction = this.frame - this._frameWhole;
    this._posedCount = 0;
    this._presenceChanged = false;
    if (this._humanoids) this._humanoids.beginFrame();
    this.timeline.forEachRigAt(this._frameWhole, this._visitRig);
    if (this._humanoids) this._humanoids.endFrame();
    if (this._presenceChanged || this._posedCount !== this._present.size) this._updatePresent();
    this._emitTimeUpdate();
  }

  // 'timeupdate' with one reused Event, unless a listener caused this pass while it is dispatched.
  _emitTimeUpdate() {
    if (this._inTimeUpdate) { this.dispatchEvent(new Event('timeupdate')); return; }
    this._inTimeUpdate = true;
    try { this.dispatchEvent(this._timeUpdate); } finally { this._inTimeUpdate = false; }
  }

  // One rig of _apply: rig has data at frame index `index` (the playhead's whole frame).
  _poseRig(rig, index) {
    const id = rig.id;
    const model = this._modelFor(id, rig);
    if (!model) return;
    this._posedAt.set(id, this._frameStamp);
    this._posedCount++;
    if (!this._present.has(id)) this._presenceChanged = true;
    const f0 = this._frameWhole, t = this._frameFraction;  // of this pass (_apply)
    const pose = this._poseBuffer(id, rig);
    let next = null;
    if (t > 0) {
      if (index + 1 <= rig.endFrame - rig.startFrame) { next = this._next; next.rig = rig; next.index = index + 1; }
      else next = this.timeline.lookup(id, f0 + 1, this._next);
    }
    if (next) samplePair(rig, index, next.rig, next.index, t, pose);
    else samplePair(rig, index, rig, index, 0, pose);
    pose.frame = this.frame;
    model.object.visible = !this._hidden.has(id);  // before setPose: a batched rig is drawn by it
    model.setPose(pose);
  }

  // The rigs posed this frame become the present set; the others are hidden ('rigschange').
  _updatePresent() {
    const stamp = this._frameStamp;
    const present = new Set();
    for (const [id, model] of this.models) {
      if (this._posedAt.get(id) === stamp) present.add(id);
      else model.object.visible = false;
    }
    if (sameSet(present, this._present)) return;
    this._present = present;
    this.dispatchEvent(new Event('rigschange'));
  }

  _poseBuffer(id, rig) {
    let pose = this._poses.get(id);
    if (!pose || pose.boneRot.length !== rig.numRot * 4 || pose.boneOff.length !== rig.numOff * 3 || pose.boneLen.length !== rig.numLen) {
      pose = createPose(rig);
      this._poses.set(id, pose);
    }
    return pose;
  }

  _modelFor(id, rig) {
    let model = this.models.get(id);
    // A rig whose shape changed between segments (another type or counts) gets a new model.
    const info = this.rigInfo.get(id);
    if (model && info && (info.numRot !== rig.numRot || info.numOff !== rig.numOff || info.type !== rig.type)) {
      model.dispose();
      model = null;
    }
    if (!model) {
      if (this.models.size >= this.maxRigs) {
        if (!this._rigLimitReported) this.dispatchEvent(new CustomEvent('riglimit', { detail: { limit: this.maxRigs } }));
        this._rigLimitReported = true;
        return null;
      }
      model = this._createModel(rig);
      this.models.set(id, model);
      this.rigInfo.set(id, { id, type: rig.type, name: rig.name, numRot: rig.numRot, numOff: rig.numOff });
      this.dispatchEvent(new CustomEvent('rigadded', { detail: { id, model } }));
    }
    return model;
  }

  // Humanoids are handles of the one batch; balls and other rigs are scene objects of their own.
  _createModel(rig) {
    const options = this.modelOptions(rig);
    if (!isHumanoidRig(rig)) {
      const model = createRigModel(rig, options);
      this.parent.add(model.object);
      return model;
    }
    if (!this._humanoids) this._humanoids = new HumanoidBatch(this.parent, { maxRigs: this.maxRigs });
    return this._humanoids.create(rig, options);
  }

  _registerRigs(segment) {
    for (const rig of segment.rigs) {
      if (this.rigInfo.has(rig.id)) continue;
      const model = this._modelFor(rig.id, rig);
      if (model) model.object.visible = false;
    }
  }

  // Rigs that no cached segment mentions any more are disposed: a long session with players
  // coming and going keeps a bounded scene.
  _dropForgottenRigs() {
    const ids = this.timeline.cachedRigIds();
    for (const [id, model] of this.models) {
      if (ids.has(id) || this._present.has(id)) continue;
      model.dispose();
      this.models.delete(id);
      this.rigInfo.delete(id);
      this._poses.delete(id);
      this._posedAt.delete(id);
      this.dispatchEvent(new CustomEvent('rigremoved', { detail: { id } }));
    }
  }

  // --- live mode: target latency, jitter buffer, catch-up.

  // The timeline owns the rule (option, else the manifest's, else 3 segments): its 404 retries
  // are bounded by the same figure.
  get targetLatency() {
    return this.timeline ? this.timeline.liveTargetLatency() : (this.targetLatencyOption || 3);
  }

  /** Live: seconds without manifest progress before the source is reported as stalled. */
  get staleSeconds() {
    if (this.staleSecondsOption) return this.staleSecondsOption;
    return Math.max(6, 3 * (this.timeline ? this.timeline.segmentSeconds() : 1));
  }

  // The newest frame that exists, extrapolated between manifest updates (segments arrive in steps).
  _liveEdge() {
    const tl = this.timeline;
    return extrapolatedEdge(tl.endFrame ?? 0, tl.segmentSeconds() * tl.fps, (performance.now() - tl.liveEdgeTime) / 1000, tl.fps);
  }

  // Last frame of the decoded range that holds the playhead (the jitter buffer's content).
  _decodedAhead() {
    const f = Math.floor(this.frame);
    for (const [a, b] of this.timeline.bufferedRanges()) if (f >= a && f <= b) return b;
    return this.frame;
  }

  _liveStartFrame() {
    const edge = this.timeline.endFrame ?? 0;
    return Math.max(this.timeline.startFrame ?? 0, edge - this.targetLatency * this.fps);
  }

  _updateLiveState() {
    const latency = (this._liveEdge() - this.frame) / this.fps;
    const buffered = (this._decodedAhead() - this.frame) / this.fps;
    this.liveState.live = true;
    this.liveState.latency = latency;
    this.liveState.buffered = buffered;
    this._updateSourceStall();
    return { latency, buffered };
  }

  // A live source whose manifest has not grown for staleSeconds is stalled (the producer paused
  // or died, or every poll fails): mode 'stalled' with the seconds in stalledFor, one
  // 'sourcestalled' event, and 'sourceresumed' when a new segment is listed.
  _updateSourceStall() {
    const quiet = (performance.now() - this.timeline.liveEdgeTime) / 1000;
    const stalled = quiet > this.staleSeconds;
    this.liveState.stalledFor = stalled ? quiet : 0;
    if (stalled) this.liveState.mode = 'stalled';
    else if (this.liveState.mode === 'stalled') this.liveState.mode = 'live';
    if (stalled === this.sourceStalled) return;
    this.sourceStalled = stalled;
    this.dispatchEvent(new CustomEvent(stalled ? 'sourcestalled' : 'sourceresumed', { detail: { seconds: quiet } }));
  }

  // The live stream ended (endList): no live mode, latency = what is left to play.
  _reportEnded() {
    if (this.sourceStalled) this.dispatchEvent(new CustomEvent('sourceresumed', { detail: { seconds: 0 } }));
    this.sourceStalled = false;
    Object.assign(this.liveState, { live: false, mode: 'ended', rate: 1, stalledFor: 0 });
    this._updateEndedState();
  }

  _updateEndedState() {
    this.liveState.latency = Math.max(0, ((this.endFrame ?? this.frame) - this.frame) / this.fps);
    this.liveState.buffered = Math.max(0, (this._decodedAhead() - this.frame) / this.fps);
  }

  // A restarted live stream: start again at its live edge minus the target latency.
  _followRestart() {
    this.frame = this._liveStartFrame();
    this._dropForgottenRigs();
    this.timeline.update(Math.floor(this.frame));
  }

  // Live: frames without data (a segment skipped after its retries, a gap in the stream) are not
  // worth waiting through when behind the target: the playhead moves on to the next segment that
  // can play, at most up to the target latency, instead of catching up at 1.25x for many seconds.
  _skipLiveGap(frame) {
    const tl = this.timeline, f = Math.floor(frame);
    if (tl.entriesAt(f).some((e) => e.status !== 'error')) return frame;
    const target = this._liveEdge() - this.targetLatency * this.fps;
    if (frame >= target) return frame;
    const next = tl.nextPlayableStart(f);
    return Math.max(frame, Math.min(next ?? target, target));
  }

  // Playback rate multiplier for live (see liveControl); a jump moves the playhead itself.
  _liveRate() {
    const { latency, buffered } = this._updateLiveState();
    const target = this.targetLatency;
    const { rate, mode } = liveControl(latency, buffered, target, this.stalled, this.fps);
    if (mode === 'jumped') this.frame = Math.max(this.frame, this._liveEdge() - target * this.fps);
    this.liveState.mode = this.sourceStalled ? 'stalled' : mode;
    this.liveState.rate = rate;
    return rate;
  }
}


// A recorded source whose first segments all failed (and none decoded) cannot be played: say so
// instead of showing an empty scene. The error is the first segment's, renamed for the player.
function checkSomethingDecoded(timeline, url) {
  const first = timeline.entriesAt(Math.floor(timeline.startFrame ?? 0));
  if (timeline.cachedCount > 0 || !first.length || !first.every((e) => e.status === 'error')) return;
  const cause = first[0].error || {};
  throw new RigLoadError({
    message: `RigPlayer: no segment of ${url} could be decoded (${first.length} tried; first: ${cause.message || cause})`,
    code: cause.code || 'INTERNAL', path: cause.path || '', url: cause.url || first[0].url,
  });
}

// The RigLoader options among a player's options.
function loaderOptions(options) {
  const out = {};
  for (const key of ['decoder', 'worker', 'workers', 'limits', 'partial', 'wasmUrl', 'wasmBinary', 'workerUrl']) {
    if (options[key] !== undefined) out[key] = options[key];
  }
  return out;
}

function sameSet(a, b) {
  if (a.size !== b.size) return false;
  for (const x of a) if (!b.has(x)) return false;
  return true;
}
