// Types of rigstream/three (web/three/index.js).
import * as THREE from 'three';
import type { DecoderLimits } from 'rigstream';
export type { DecoderLimits };

/** One decoded rig with owned Float32Arrays (copied out of the decoder's memory). */
export interface PlainRig {
  id: string;
  type: string;
  name: string;
  startFrame: number;
  endFrame: number;
  frameCount: number;
  numRot: number;
  numOff: number;
  numLen: number;
  loc: Float32Array;
  boneRot: Float32Array;
  boneOff: Float32Array;
  boneLen: Float32Array;
}

/** A decoded segment as RigLoader returns it (no free() needed). */
export interface PlainSegment {
  version: string;
  startFrame: number;
  endFrame: number;
  fps: number;
  rigs: PlainRig[];
}

/** A segment that could not be fetched or decoded. */
export class RigLoadError extends Error {
  constructor(init: { message: string; code: string; path?: string; url?: string });
  /** Decoder error code name (e.g. "ZFP_TRUNCATED"), "HTTP_<status>", "NETWORK", "WORKER", "DISPOSED". */
  code: string;
  /** JSON path inside the segment, '' when none. */
  path: string;
  url: string;
}

/** three.js loader of rig JSON segments; decodes in a module worker (main thread fallback). */
export class RigLoader extends THREE.Loader<PlainSegment> {
  /** options.worker: decode in a module worker (default true). options.limits: the decoder's
   *  resource caps (default: the decoder's defaults); maxInputBytes also caps fetched bodies.
   *  Throws TypeError for an unknown limit name or a value that is not a non-negative integer. */
  constructor(manager?: THREE.LoadingManager, options?: { worker?: boolean; limits?: DecoderLimits });
  useWorker: boolean;
  /** The limits passed in (a checked copy). */
  readonly limits: DecoderLimits;
  /** Largest segment body fetched, in bytes. */
  readonly maxSegmentBytes: number;
  load(url: string, onLoad: (segment: PlainSegment) => void, onProgress?: (event: ProgressEvent) => void,
    onError?: (err: unknown) => void): void;
  parse(data: ArrayBuffer | Uint8Array | string, onLoad: (segment: PlainSegment) => void, onError?: (err: unknown) => void): void;
  parseAsync(data: ArrayBuffer | Uint8Array | string): Promise<PlainSegment>;
  dispose(): void;
}

/** A manifest that cannot be used; `path` names the field. */
export class ManifestError extends Error {
  constructor(path: string, message: string);
  code: 'BAD_MANIFEST';
  path: string;
}

export const MAX_MANIFEST_SEGMENTS: number;

export interface ManifestSegment { url: string; startFrame: number; endFrame: number }

export interface ParsedManifest {
  type: 'recorded' | 'live';
  /** type "live" and endList false */
  live: boolean;
  fps: number | null;
  endList: boolean;
  targetLatency: number | null;
  push: string | null;
  segments: ManifestSegment[];
  problems: { path: string; message: string }[];
}

/** Validates a parsed manifest (docs/manifest.md), resolving uris against baseUrl. */
export function parseManifest(json: unknown, baseUrl: string): ParsedManifest;

export interface TimelineOptions {
  maxCachedSegments?: number;
  aheadSeconds?: number;
  behindSeconds?: number;
  concurrency?: number;
  liveRetries?: number;
  pollSeconds?: number | null;
  push?: boolean;
}

export interface TimelineEntry {
  url: string;
  startFrame: number;
  endFrame: number;
  status: 'idle' | 'loading' | 'ready' | 'error';
  segment: PlainSegment | null;
  error: unknown;
}

/** The segments of one source on the frame axis, with prefetch, a bounded cache and live following.
 *  Events: segmentloaded, segmenterror, manifesterror, progress, buffered, evicted, liveedge, ended, settled. */
export class SegmentTimeline extends EventTarget {
  constructor(loader: RigLoader, options?: TimelineOptions);
  readonly entries: TimelineEntry[];
  fps: number;
  type: 'recorded' | 'live';
  live: boolean;
  endList: boolean;
  targetLatency: number | null;
  pushConnected?: boolean;
  open(url: string): Promise<{ kind: 'manifest' | 'segment'; type: 'recorded' | 'live' }>;
  readonly startFrame: number | null;
  readonly endFrame: number | null;
  readonly cachedCount: number;
  bufferedRanges(): [number, number][];
  entriesAt(frame: number): TimelineEntry[];
  lookup(id: string, frame: number): { rig: PlainRig; index: number } | null;
  rigsAt(frame: number): Map<string, { rig: PlainRig; index: number }>;
  cachedRigIds(): Set<string>;
  isSettled(frame: number): boolean;
  ensure(frame: number): Promise<void>;
  update(frame: number): void;
  refresh(): Promise<void>;
  close(): void;
}

/** Pose buffer of sampleRig: loc (3), rot (numRot*4, normalised xyzw), off (numOff*3). */
export interface Pose { loc: Float64Array; rot: Float64Array; off: Float64Array }

/** What every rig model offers. */
export interface RigModel {
  readonly kind: 'humanoid' | 'ball' | 'generic';
  readonly id: string;
  readonly object: THREE.Object3D;
  setPose(pose: Pose): void;
  /** World positions read from the scene graph. */
  jointPositions(): [number, number, number][];
  labelAnchor(target: THREE.Vector3): THREE.Vector3;
  dispose(): void;
}

export class HumanoidModel implements RigModel {
  constructor(rig: Partial<PlainRig> & { id: string; numRot: number }, options?: { color?: THREE.ColorRepresentation });
  readonly kind: 'humanoid';
  readonly id: string;
  readonly object: THREE.Group;
  readonly bones: THREE.Bone[];
  readonly skeleton: THREE.Skeleton;
  readonly mesh: THREE.SkinnedMesh;
  readonly lengths: number[];
  setPose(pose: Pose): void;
  jointPositions(): [number, number, number][];
  labelAnchor(target: THREE.Vector3): THREE.Vector3;
  dispose(): void;
}

export class BallModel implements RigModel {
  constructor(rig: { id: string }, options?: { radius?: number });
  readonly kind: 'ball';
  readonly id: string;
  readonly object: THREE.Mesh;
  readonly mesh: THREE.Mesh;
  setPose(pose: Pose): void;
  jointPositions(): [number, number, number][];
  labelAnchor(target: THREE.Vector3): THREE.Vector3;
  dispose(): void;
}

/** Offsets drawn (and reported as joints) per generic rig. */
export const MAX_GENERIC_POINTS: number;

export class GenericRigModel implements RigModel {
  constructor(rig: { id: string; numOff: number }, options?: { color?: THREE.ColorRepresentation });
  readonly kind: 'generic';
  readonly id: string;
  readonly object: THREE.Group;
  setPose(pose: Pose): void;
  jointPositions(): [number, number, number][];
  labelAnchor(target: THREE.Vector3): THREE.Vector3;
  dispose(): void;
}

export function createRigModel(rig: PlainRig, options?: { color?: THREE.ColorRepresentation }): RigModel;
export function createHumanoid(rig?: Partial<PlainRig> & { id: string; numRot: number }, options?: { color?: THREE.ColorRepresentation }): HumanoidModel;
export function colorForId(id: string): THREE.Color;

export interface PlayerState {
  frame: number;
  playing: boolean;
  rigs: { id: string; type: string; name: string; kind: RigModel['kind']; joints: [number, number, number][] }[];
}

export interface LiveState {
  live: boolean;
  /** seconds behind the (extrapolated) live edge */
  latency: number;
  /** seconds decoded ahead of the playhead */
  buffered?: number;
  mode: 'off' | 'live' | 'buffering' | 'catching-up' | 'slowing' | 'jumped';
  rate: number;
}

export interface RigPlayerOptions {
  parent?: THREE.Object3D;
  loader?: RigLoader;
  timeline?: TimelineOptions;
  modelOptions?: (rig: PlainRig) => { color?: THREE.ColorRepresentation };
  loop?: boolean;
  speed?: number;
  targetLatency?: number | null;
  /** rigs drawn at most (default 512); more are skipped with one 'riglimit' event */
  maxRigs?: number;
}

/** Plays a segment or manifest into a scene. Events: play, pause, ended, timeupdate, rigschange,
 *  rigadded, rigremoved, riglimit, segmenterror, manifesterror, progress, buffered, liveedge. */
export class RigPlayer extends EventTarget {
  constructor(options?: RigPlayerOptions);
  readonly object: THREE.Group;
  readonly loader: RigLoader;
  timeline: SegmentTimeline | null;
  readonly models: Map<string, RigModel>;
  readonly rigInfo: Map<string, { id: string; type: string; name: string; numRot: number; numOff: number }>;
  frame: number;
  playing: boolean;
  stalled: boolean;
  loop: boolean;
  speed: number;
  readonly liveState: LiveState;
  readonly startFrame: number | null;
  readonly endFrame: number | null;
  readonly fps: number;
  readonly isLive: boolean;
  readonly targetLatency: number;
  load(url: string): Promise<void>;
  play(): void;
  pause(): void;
  setSpeed(speed: number): void;
  seek(frame: number): Promise<void>;
  update(dt: number): void;
  setRigHidden(id: string, hidden: boolean): void;
  presentRigs(): string[];
  state(): PlayerState;
  closeSource(): void;
  dispose(): void;
}

/** The live controller: playback rate and mode from latency and decoded seconds ahead (docs/player.md). */
export function liveControl(latency: number, buffered: number, target: number, stalled?: boolean, fps?: number):
  { rate: number; mode: LiveState['mode'] };

/** A decoded frame range of one rig as an AnimationClip (tracks named after HumanoidModel bones). */
export function toAnimationClip(segments: PlainSegment | PlainSegment[], rigId: string,
  options?: { startFrame?: number; endFrame?: number; name?: string; fps?: number }): THREE.AnimationClip;

export function sampleRig(a: PlainRig, ia: number, b: PlainRig, ib: number, t: number, out: Pose): void;
export function slerpQuat(a: ArrayLike<number>, ao: number, b: ArrayLike<number>, bo: number, t: number,
  dst: { [i: number]: number }, d: number): void;
export function normalizeQuat(src: ArrayLike<number>, o: number, dst: { [i: number]: number }, d: number): void;
export function createPoseBuffer(rig: { numRot: number; numOff: number }): Pose;

export const HUMANOID_JOINTS: readonly string[];
export const HUMANOID_PARENTS: readonly number[];
export const HUMANOID_REST_ROTATIONS: readonly (readonly [number, number, number, number])[];
export const HUMANOID_JOINT_COUNT: 20;
export const DEFAULT_BONE_LENGTHS: readonly number[];
export const DEFAULT_OFFSETS: readonly (readonly [number, number, number])[];
export const OFFSET_JOINTS: Readonly<Record<number, number>>;
export function isHumanoidRig(rig: { numRot: number }): boolean;
export function isBallRig(rig: { numRot: number; type: string }): boolean;
export function boneLengthsOf(rig: { numLen: number; boneLen?: ArrayLike<number> }): number[];
