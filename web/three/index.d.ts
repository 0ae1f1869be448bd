// Types of rigstream/three (web/three/index.js).
import * as THREE from 'three';
import type {
  DecoderLimits, Decoder, WorkerDecoder, RigArrays, SegmentArrays, RigPose, RigErrorCode, Bytes,
} from 'rigstream';
export type { DecoderLimits };
export {
  HUMANOID_JOINTS, HUMANOID_PARENTS, HUMANOID_REST_ROTATIONS, HUMANOID_JOINT_COUNT,
  DEFAULT_BONE_LENGTHS, DEFAULT_OFFSETS, OFFSET_JOINTS,
} from 'rigstream';

/** One decoded rig with owned Float32Arrays (rigstream's RigArrays). */
export type PlainRig = RigArrays;

/** A decoded segment as RigLoader returns it (rigstream's SegmentArrays: no free() needed). */
export type PlainSegment = SegmentArrays;

/** Codes of RigLoadError: the decoder's (RigErrorCode), HTTP_<status>, and the loader's own. */
export type RigLoadErrorCode = RigErrorCode | `HTTP_${number}` | 'NETWORK' | 'TOO_LARGE' | 'WORKER'
  | 'WASM_LOAD' | 'DISPOSED' | 'SEGMENT_FREED' | 'INTERNAL';

/** A segment that could not be fetched or decoded. */
export class RigLoadError extends Error {
  constructor(init: { message: string; code: RigLoadErrorCode; path?: string; url?: string });
  readonly name: 'RigLoadError';
  /** The decoder's error code (e.g. "ZFP_TRUNCATED"), "HTTP_<status>", or the loader's own:
   *  NETWORK (fetch failed), TOO_LARGE (body over maxInputBytes), WORKER / WASM_LOAD (the decoder
   *  could not start), DISPOSED / SEGMENT_FREED (the loader or decoder was stopped), INTERNAL (a bug). */
  code: RigLoadErrorCode;
  /** JSON path inside the segment, '' when none. */
  path: string;
  url: string;
}

/** Anything RigLoader can decode with: rigstream's createDecoder() or createWorkerDecoder(). */
export type RigDecoder = (Pick<Decoder, 'decode'> & Partial<Pick<Decoder, 'release'>>)
  | (Pick<WorkerDecoder, 'decode'> & Partial<Pick<WorkerDecoder, 'release'>>);

export interface RigLoaderOptions {
  /** Decode with this decoder (see setDecoder); the loader then creates none. */
  decoder?: RigDecoder;
  /** Use the package's worker pool (default true where Worker exists), else this thread. */
  worker?: boolean;
  /** Workers of the loader's own pool (default 1). */
  workers?: number;
  /** The decoder's resource caps; maxInputBytes also caps fetched bodies. */
  limits?: DecoderLimits;
  /** Keep the rigs that decode and list the others in the result's `errors` (default true); false:
   *  one bad rig fails the whole segment. */
  partial?: boolean;
  /** Where the loader's own decoder finds its .wasm / the module bytes / its worker script. */
  wasmUrl?: string | URL;
  wasmBinary?: Bytes;
  workerUrl?: string | URL;
}

/** three.js loader of rig JSON segments; decodes with an injected decoder or its own worker pool. */
export class RigLoader extends THREE.Loader<PlainSegment> {
  /** Throws TypeError for an unknown limit name or a value that is not a non-negative integer. */
  constructor(manager?: THREE.LoadingManager, options?: RigLoaderOptions);
  useWorker: boolean;
  /** The limits passed in (a checked copy). */
  readonly limits: DecoderLimits;
  /** Largest segment body fetched, in bytes. */
  readonly maxSegmentBytes: number;
  /** Decode with `decoder` from now on (not destroyed by dispose()). Returns this. */
  setDecoder(decoder: RigDecoder): this;
  /** onProgress gets a real ProgressEvent (loaded, total: Content-Length or 0, lengthComputable)
   *  as three's FileLoader gives, once per arriving chunk. */
  load(url: string, onLoad: (segment: PlainSegment) => void, onProgress?: (event: ProgressEvent) => void,
    onError?: (err: unknown) => void, request?: SegmentRequest): void;
  loadAsync(url: string, onProgress?: (event: ProgressEvent) => void, request?: SegmentRequest): Promise<PlainSegment>;
  parse(data: ArrayBuffer | Uint8Array | string, onLoad: (segment: PlainSegment) => void, onError?: (err: unknown) => void): void;
  parseAsync(data: ArrayBuffer | Uint8Array | string): Promise<PlainSegment>;
  /** Hands a result back to the decoder in use (its release(), when it has one), whose later
   *  results reuse the buffer; every view of `segment` is detached a microtask later. Nothing
   *  happens after dispose(). SegmentTimeline calls it for segments leaving its cache. */
  release(segment: PlainSegment): void;
  /** Stops the decoder the loader created itself. */
  dispose(): void;
}

/** Per-request fetch settings of RigLoader.load / loadAsync. */
export interface SegmentRequest {
  /** fetch cache mode for this request ('no-cache': revalidate a name a restarted stream reuses) */
  cache?: RequestCache;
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
  /** the live stream's identity (`stream`): a new value means the stream restarted */
  stream: string | null;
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
  /** most retries of a live segment answering 404 (default 4; see retrySchedule) */
  liveRetries?: number;
  /** total seconds a live 404 segment is retried (default: half the target latency) */
  retrySeconds?: number | null;
  /** the player's target latency, overriding the manifest's (RigPlayer passes its option) */
  targetLatency?: number | null;
  pollSeconds?: number | null;
  push?: boolean;
  /** hand segments leaving the cache back to the loader's decoder (default true; see SegmentTimeline) */
  releaseSegments?: boolean;
}

/** A rig a partially decoded segment could not read (SegmentTimeline / RigPlayer 'rigerror'). */
export interface RigErrorDetail {
  url: string;
  startFrame: number;
  endFrame: number;
  /** the rig's id when the decoder could read it, else null */
  id: string | null;
  /** JSON path inside the segment */
  path: string;
  code: string;
  message: string;
}

export interface TimelineEntry {
  url: string;
  startFrame: number;
  endFrame: number;
  status: 'idle' | 'loading' | 'ready' | 'error';
  segment: PlainSegment | null;
  error: unknown;
  /** never fetched: more than maxOverlap later entries cover its frames (reported once) */
  shadowed: boolean;
}

/** The segments of one source on the frame axis, with prefetch, a bounded cache and live following.
 *  Events: segmentloaded, segmenterror, rigerror (RigErrorDetail), manifesterror, progress,
 *  buffered, evicted, liveedge, ended, settled, restart ({reason, previousEndFrame}).
 *  A segment of 'segmentloaded' is the timeline's until it leaves the cache ('evicted', a restart,
 *  close(), or a long live session dropping entries far behind the playhead): then its arrays go
 *  back to the decoder (loader.release()) and are detached, so copy what must outlive that, or
 *  pass releaseSegments: false. */
export class SegmentTimeline extends EventTarget {
  constructor(loader: RigLoader, options?: TimelineOptions);
  readonly entries: TimelineEntry[];
  fps: number;
  type: 'recorded' | 'live';
  live: boolean;
  endList: boolean;
  targetLatency: number | null;
  /** false until the push channel opens, and again once it errs or the stream ends */
  pushConnected: boolean;
  /** the manifest's `stream` identity (null when it has none) */
  streamId: string | null;
  /** most entries used for one frame: min(8, maxCachedSegments - 1) */
  readonly maxOverlap: number;
  /** performance.now() when the newest listed frame last grew */
  liveEdgeTime: number;
  open(url: string): Promise<{ kind: 'manifest' | 'segment'; type: 'recorded' | 'live' }>;
  readonly startFrame: number | null;
  readonly endFrame: number | null;
  readonly cachedCount: number;
  bufferedRanges(): [number, number][];
  /** Entries covering `frame`, oldest first. */
  entriesAt(frame: number): TimelineEntry[];
  /** Where rig `id` has data at `frame` (written into `out` when given), else null. */
  lookup(id: string, frame: number, out?: { rig: PlainRig; index: number }): { rig: PlainRig; index: number } | null;
  /** visit(rig, index) for every rig with data at `frame`, each id once, allocating nothing. */
  forEachRigAt(frame: number, visit: (rig: PlainRig, index: number) => void): void;
  rigsAt(frame: number): Map<string, { rig: PlainRig; index: number }>;
  cachedRigIds(): Set<string>;
  isSettled(frame: number): boolean;
  ensure(frame: number): Promise<void>;
  update(frame: number): void;
  /** First frame after `frame` where a segment that has not failed starts (null: none). */
  nextPlayableStart(frame: number): number | null;
  /** Seconds between the retries of a live 404 segment (their sum within retrySeconds). */
  retrySchedule(): number[];
  /** The target latency option, else the manifest's, else 3 segment durations (at least 1 s). */
  liveTargetLatency(): number;
  /** Duration of the newest segment in seconds (1 when none). */
  segmentSeconds(): number;
  /** Seconds until the next manifest poll (backs off after failed polls, up to max(4 s, poll)). */
  pollDelaySeconds(): number;
  /** Refreshes the manifest now unless failed polls are backing off (push events call it). */
  pushRefresh(): void;
  refresh(): Promise<void>;
  close(): void;
}

/** A sampled pose (rigstream's RigPose: createPose / samplePair). */
export type Pose = RigPose;

/** What every rig model offers. */
export interface RigModel {
  readonly kind: 'humanoid' | 'ball' | 'generic';
  readonly id: string;
  /** The rig's scene object; for a batched humanoid (BatchedHumanoid) a handle outside the scene
   *  whose `visible` says whether it is drawn. */
  readonly object: THREE.Object3D;
  /** Its colour (humanoids, generic rigs). */
  readonly color?: THREE.Color;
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
  readonly color: THREE.Color;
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

/** Every humanoid of a RigPlayer in one draw call: one InstancedMesh of one shared bone-space
 *  geometry, posed in the vertex shader from one float texture (docs/player.md, "Many rigs"). */
export class HumanoidBatch {
  constructor(parent: THREE.Object3D, options?: { maxRigs?: number });
  /** The one mesh (replaced by a larger one when the batch grows). */
  readonly mesh: THREE.InstancedMesh;
  /** The bone texture's data, one row per instance: per bone 3 RGBA texels (world rotation
   *  xyzw; world position xyz + skin scale; position in the parent's frame xyz + 0). */
  readonly boneData: Float32Array;
  readonly texture: THREE.DataTexture;
  readonly geometry: THREE.BufferGeometry;
  /** Instances drawn this frame; instances the mesh and texture hold. */
  readonly count: number;
  readonly capacity: number;
  create(rig: PlainRig, options?: { color?: THREE.ColorRepresentation }): BatchedHumanoid;
  beginFrame(): void;
  endFrame(): void;
  dispose(): void;
}

/** One humanoid of a HumanoidBatch (what RigPlayer.models holds for humanoids). */
export class BatchedHumanoid implements RigModel {
  readonly kind: 'humanoid';
  readonly id: string;
  readonly object: THREE.Object3D;
  readonly color: THREE.Color;
  readonly lengths: number[];
  /** The 20 joint positions of the last pose (x, y, z each), in the batch mesh's frame. */
  readonly joints: Float64Array;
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
  /** 'stalled': the manifest has not grown for staleSeconds; 'ended': the stream ended (live false) */
  mode: 'off' | 'live' | 'buffering' | 'catching-up' | 'slowing' | 'jumped' | 'stalled' | 'ended';
  rate: number;
  /** seconds without manifest progress while stalled, else 0 */
  stalledFor?: number;
}

export interface RigPlayerOptions extends RigLoaderOptions {
  parent?: THREE.Object3D;
  /** The loader to use (default: a new RigLoader made with the RigLoaderOptions given here). */
  loader?: RigLoader;
  timeline?: TimelineOptions;
  modelOptions?: (rig: PlainRig) => { color?: THREE.ColorRepresentation };
  loop?: boolean;
  speed?: number;
  targetLatency?: number | null;
  /** live: seconds without manifest progress before 'stalled' (default max(6, 3 segment durations)) */
  staleSeconds?: number | null;
  /** rigs drawn at most (default 512); more are skipped with one 'riglimit' event */
  maxRigs?: number;
}

/** The events of RigPlayer and the detail each carries. */
export interface RigPlayerEventMap {
  play: Event;
  pause: Event;
  ended: Event;
  timeupdate: Event;
  rigschange: Event;
  rigadded: CustomEvent<{ id: string; model: RigModel }>;
  rigremoved: CustomEvent<{ id: string }>;
  riglimit: CustomEvent<{ limit: number }>;
  segmenterror: CustomEvent<{ url: string; startFrame: number; endFrame: number; error: RigLoadError | Error }>;
  rigerror: CustomEvent<RigErrorDetail>;
  restart: CustomEvent<{ reason: string; previousEndFrame: number | null }>;
  sourcestalled: CustomEvent<{ seconds: number }>;
  sourceresumed: CustomEvent<{ seconds: number }>;
  manifesterror: CustomEvent<{ error: ManifestError | RigLoadError | Error }>;
  progress: CustomEvent<{ url: string; loaded: number; total: number }>;
  buffered: CustomEvent<null>;
  liveedge: CustomEvent<null>;
}

/** Plays a segment or manifest into a scene. Events: RigPlayerEventMap. */
export class RigPlayer extends EventTarget {
  constructor(options?: RigPlayerOptions);
  addEventListener<K extends keyof RigPlayerEventMap>(type: K, listener: (this: RigPlayer, event: RigPlayerEventMap[K]) => void,
    options?: boolean | AddEventListenerOptions): void;
  addEventListener(type: string, listener: EventListenerOrEventListenerObject | null, options?: boolean | AddEventListenerOptions): void;
  removeEventListener<K extends keyof RigPlayerEventMap>(type: K, listener: (this: RigPlayer, event: RigPlayerEventMap[K]) => void,
    options?: boolean | EventListenerOptions): void;
  removeEventListener(type: string, listener: EventListenerOrEventListenerObject | null, options?: boolean | EventListenerOptions): void;
  readonly object: THREE.Group;
  readonly loader: RigLoader;
  timeline: SegmentTimeline | null;
  readonly models: Map<string, RigModel>;
  /** Draws every humanoid rig (null before the first one). */
  readonly humanoids: HumanoidBatch | null;
  readonly rigInfo: Map<string, { id: string; type: string; name: string; numRot: number; numOff: number }>;
  frame: number;
  playing: boolean;
  stalled: boolean;
  /** live: the manifest has not grown for staleSeconds */
  sourceStalled: boolean;
  readonly staleSeconds: number;
  loop: boolean;
  speed: number;
  readonly liveState: LiveState;
  readonly startFrame: number | null;
  readonly endFrame: number | null;
  readonly fps: number;
  readonly isLive: boolean;
  readonly targetLatency: number;
  /** Resolves when the source is open; rejects with RigLoadError / ManifestError when it cannot
   *  be used, including a recorded source none of whose first segments could be decoded. */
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

/** Where offset joint `joint` (1, 5, 12, 15) sits in its parent bone's frame (docs/skeleton.md);
 *  applyFrameInverse(v, frameJoint) takes v from world space into joint frameJoint's frame. */
export function offsetJointPosition(joint: number, offset: ArrayLike<number> | null,
  applyFrameInverse: (v: number[], frameJoint: number) => void, lengths: ArrayLike<number>, out: number[]): number[];
/** World rotations W_j = W_parent * local_j of the 20 joints into out (returned). */
export function worldRotations(locals: readonly THREE.Quaternion[], out: THREE.Quaternion[]): THREE.Quaternion[];
export function isHumanoidRig(rig: { numRot: number }): boolean;
export function isBallRig(rig: { numRot: number; type: string }): boolean;
export function boneLengthsOf(rig: { numLen: number; boneLen?: ArrayLike<number> }): number[];
