// Types of the `rigstream` package entries (dist/index.js, dist/node.js, dist/inline.js: one API).
// Hand-written, except constants.d.ts, which the C++ core's generator prints; checked by
// `tsc --noEmit --strict` in tools/test-js.sh for a consumer with the DOM lib and one with only
// @types/node (so nothing here may need the DOM lib).
import type { ErrorCodeName, MetricsOptionName, RIG_FIGURES, TEAM_FIGURES } from './constants.js';

export type { ErrorCodeName, MetricsOptionName };
export {
  ERROR_CODES, LIMIT_NAMES, DEFAULT_LIMITS, FIELD_NAMES,
  HUMANOID_JOINTS, HUMANOID_PARENTS, HUMANOID_JOINT_COUNT, HUMANOID_REST_ROTATIONS,
  DEFAULT_BONE_LENGTHS, DEFAULT_OFFSETS, OFFSET_JOINTS, OFFSET_FRAME_JOINTS, OFFSET_BASE_JOINTS,
  RIG_FIGURES, TEAM_FIGURES,
} from './constants.js';

declare global {
  // Symbol.dispose for libs older than esnext.disposable (the same declaration @types/node makes).
  interface SymbolConstructor {
    readonly dispose: unique symbol;
  }
}

/** Names of the C++ error codes a decode can fail with (rigstream::ErrorCode but OK). */
export type RigErrorCode = Exclude<ErrorCodeName, 'OK'>;

/** A compiled WebAssembly module (WebAssembly.Module where the lib declares it). */
export type WasmModule = typeof globalThis extends { WebAssembly: { Module: abstract new (...args: never[]) => infer M } } ? M : object;

/** Bytes: an ArrayBuffer or any view of one. */
export type Bytes = ArrayBuffer | ArrayBufferView;

/** Thrown when a segment cannot be decoded. */
export class RigDecodeError extends Error {
  constructor(code: RigErrorCode, path: string, detail: string);
  readonly name: 'RigDecodeError';
  /** The C++ error code's name, e.g. "ZFP_TRUNCATED". */
  readonly code: RigErrorCode;
  /** JSON path of the problem, e.g. "rigs[1].boneRot"; "" for the input as a whole. */
  readonly path: string;
  /** The message without the path. */
  readonly detail: string;
}

/** Thrown when a freed segment's arrays, or a destroyed decoder, are used. */
export class SegmentFreedError extends Error {
  readonly name: 'SegmentFreedError';
  readonly code: 'SEGMENT_FREED';
}

/** Anything decode() accepts: the segment's JSON text or its bytes (UTF-8). */
export type SegmentInput = string | ArrayBufferLike | ArrayBufferView;

/** Resource caps applied before allocation (rigstream::Limits). Integers; omitted = default. */
export interface DecoderLimits {
  maxInputBytes?: number;
  maxRigs?: number;
  maxFrames?: number;
  maxJoints?: number;
  maxValuesPerField?: number;
  maxTotalValues?: number;
  maxJsonDepth?: number;
}


export interface DecoderOptions {
  /** Force the SIMD (true) or scalar (false) module; default: SIMD where the engine validates it. */
  simd?: boolean;
  limits?: DecoderLimits;
  /** false accepts any "version" string (default true: only 0.3.x). */
  strictVersion?: boolean;
  /** Where the .wasm file is (default: next to the package's JS, where bundlers put it; a
   *  relative URL is relative to the page). E.g. `import url from 'rigstream/dist/rigstream-simd.wasm?url'`. */
  wasmUrl?: string | URL;
  /** The .wasm bytes, or an already compiled module, instead of fetching. */
  wasmBinary?: Bytes;
  wasmModule?: WasmModule;
}

/** Options of createWorkerDecoder: the decoder's, plus the pool's. */
export interface WorkerDecoderOptions extends DecoderOptions {
  /** Number of workers (1 to 64; default half the cores, at most 4). */
  workers?: number;
  /** The worker script (default: the package's worker.js, which bundlers emit); for toolchains
   *  that do not follow `new Worker(new URL(...))`, a bundle of `import 'rigstream/worker'`. */
  workerUrl?: string | URL;
}

/** The Error of a .wasm that could not be loaded: its message names the URL, what came back and what to do. */
export interface RigWasmLoadError extends Error {
  readonly name: 'RigWasmLoadError';
  readonly code: 'WASM_LOAD';
  readonly url: string;
}

/** The Error of a worker that could not start or died (message says what to do). */
export interface RigWorkerError extends Error {
  readonly name: 'RigWorkerError';
  readonly code: 'WORKER';
}

/** Metadata shared by live rigs and copies. Frame ranges are inclusive. */
export interface RigInfo {
  readonly id: string;
  readonly type: string;
  readonly name: string;
  readonly startFrame: number;
  readonly endFrame: number;
  readonly frameCount: number;
  readonly numRot: number;
  readonly numOff: number;
  readonly numLen: number;
}

/** A rig's float fields (frame-major; absent fields are empty). */
export interface RigFields {
  /** Root location, xyz per frame (frameCount * 3). */
  readonly loc: Float32Array;
  /** Rotations, xyzw per joint per frame (frameCount * numRot * 4), as decoded (not normalised). */
  readonly boneRot: Float32Array;
  /** Offsets, xyz per offset per frame (frameCount * numOff * 3). */
  readonly boneOff: Float32Array;
  /** Bone lengths (numLen). */
  readonly boneLen: Float32Array;
}

/** A rig field's name, as in the JSON and FIELD_NAMES. */
export type FieldName = 'loc' | 'boneRot' | 'boneOff' | 'boneLen';

/** A rig copied out of WASM memory: safe to keep, post or transfer. */
export interface RigArrays extends RigInfo, RigFields {
  /** The fields decoded (decode option `fields`); the others are empty arrays. Always set by
   *  this package; a copy without it (another decoder's) holds every field. */
  readonly fields?: FieldName[];
}

/** A rig a partial decode left out: the error of its first bad key. */
export interface RigError {
  /** The id of the rig left out, as the JSON gave it (null when it had none). */
  readonly id: string | null;
  /** The error code's name ("ZFP_TRUNCATED"). */
  readonly code: RigErrorCode;
  /** The JSON path, naming the rig ("rigs[1].boneRot"). */
  readonly path: string;
  readonly message: string;
}

/** What decoder.decode() and the worker pool's decode() may be told. */
export interface DecodeOptions {
  /** The fields to decode (default all); the others skip base64 and zfp and read as empty arrays,
   *  with rig.fields / rig.has() telling them apart. Every JSON check still applies. */
  fields?: readonly FieldName[];
  /** The rigs to keep (default all): these ids, or the rigs whose id is in `ids` or type in
   *  `types`. The others are validated as JSON but not decoded and not in segment.rigs. */
  rigs?: readonly string[] | { ids?: readonly string[]; types?: readonly string[] };
  /** true: a rig whose own data is bad is left out and reported in segment.errors instead of
   *  failing the whole decode (segment structure, limits and JSON syntax still fail it). */
  partial?: boolean;
}

/** A segment copied out of WASM memory (segment.toArrays(), decodeMany, the worker). */
export interface SegmentArrays {
  readonly version: string;
  readonly startFrame: number;
  readonly endFrame: number;
  readonly fps: number;
  readonly rigs: RigArrays[];
  /** Rigs a partial decode left out (empty after a strict decode; always set by this package). */
  readonly errors?: RigError[];
  /** The one buffer all rig arrays view (transfer it to move the whole copy); may be longer than
   *  the views (zeroed past them) when it is a buffer handed back with release(). */
  readonly buffer: ArrayBuffer;
}

/** A pose at one (fractional) frame: own arrays, rotations normalised. */
export interface RigPose {
  /** The frame actually sampled (clamped to the rig's range). */
  frame: number;
  loc: Float32Array;
  boneRot: Float32Array;
  boneOff: Float32Array;
  boneLen: Float32Array;
}

/** World pose of a humanoid's 20 joints (seed order): own arrays. */
export interface HumanoidPose {
  /** The frame actually posed (clamped to the rig's range). */
  frame: number;
  /** 20 x (x, y, z) world positions, metres. */
  positions: Float32Array;
  /** 20 x (x, y, z, w) world rotations, normalised. */
  rotations: Float32Array;
}

/**
 * A rig of a live segment. The arrays are views of WASM memory, re-derived on each access: a view
 * stays correct until the next decode() or free() on the same decoder, after which it may be
 * detached (length 0); it never shows another segment's data. Accessing them after the segment
 * is freed throws SegmentFreedError.
 */
export interface Rig extends RigInfo, RigFields {
  /** Position of the rig in segment.rigs. */
  readonly index: number;
  /** The fields decoded (decode option `fields`), in arena order; the others are empty arrays. */
  readonly fields: readonly FieldName[];
  /** True when `field` was decoded (even if the rig has no such values, e.g. a ball's boneRot). */
  has(field: FieldName): boolean;
  /** A copy that outlives the segment. */
  copy(): RigArrays;
  /** The pose at an absolute, possibly fractional frame (clamped to the rig's range); throws
   *  RigDecodeError INVALID_ARGUMENT when a field the rig has values for was not decoded. */
  sample(frame: number, out?: RigPose): RigPose;
  /** Forward kinematics in WASM (humanoids only: numRot 20, every field with values decoded);
   *  throws RigDecodeError otherwise. */
  pose(frame: number, out?: HumanoidPose): HumanoidPose;
  toJSON(): RigArrays;
}

export interface Segment {
  readonly version: string;
  readonly startFrame: number;
  readonly endFrame: number;
  readonly fps: number;
  readonly frameCount: number;
  readonly rigs: readonly Rig[];
  /** Rigs a partial decode left out, in rig order (empty after a strict decode). */
  readonly errors: readonly RigError[];
  /** True once free() has run. */
  readonly freed: boolean;
  /** The rig with this id. */
  rig(id: string): Rig | undefined;
  /** Copies every rig into one ArrayBuffer: new, or one given back with decoder.release(). */
  toArrays(): SegmentArrays;
  /** Releases the WASM memory and detaches outstanding views. Idempotent. */
  free(): void;
  toJSON(): Omit<SegmentArrays, 'buffer'>;
  /** free(), for `using segment = decoder.decode(bytes)`. */
  [Symbol.dispose](): void;
}

/** Numeric options of the motion metrics (docs/metrics.md, "Options and defaults"); omitted = default. */
export type MotionMetricsOptions = Partial<Record<MetricsOptionName, number>> & {
  /** Explicit teams by rig id ("" = no team); others: the id's prefix before its last '-'. */
  teams?: Record<string, string> | ReadonlyArray<readonly [string, string]>;
  /** Rigs of this type are balls (default "ball"). */
  ballType?: string;
  /** Count heatmaps only inside [minX, maxX) x [minZ, maxZ) (a pitch); null: the data's bounding box. */
  heatmapBounds?: readonly [number, number, number, number] | null;
};

/** Speed bands, slowest first. */
export type SpeedBandName = 'walk' | 'jog' | 'run' | 'sprint';

/** Running figures of one rig (metres, m/s, seconds). */
/** A rig's row of metrics.figures(): the columns of RIG_FIGURES. */
export type RigFigures = { readonly id: string; readonly team: string | null; readonly type: string } &
  { readonly [K in (typeof RIG_FIGURES)[number]]: number };
/** A team's row of metrics.figures(): the columns of TEAM_FIGURES. */
export type TeamFigures = { readonly id: string } & { readonly [K in (typeof TEAM_FIGURES)[number]]: number };
export interface MotionFigures {
  readonly rigs: RigFigures[];
  readonly teams: TeamFigures[];
}

export interface RigMotion {
  readonly id: string;
  /** null for balls and rigs in no team. */
  readonly team: string | null;
  readonly type: string;
  readonly distance: number;
  readonly topSpeed: number;
  /** Smoothed speed at lastFrame. */
  readonly speed: number;
  /** The rig's last accepted frame; -1 before any. */
  readonly lastFrame: number;
  readonly sprints: number;
  /** Distance per speed band. */
  readonly bands: Readonly<Record<SpeedBandName, number>>;
  /** Time per speed band. */
  readonly bandSeconds: Readonly<Record<SpeedBandName, number>>;
  readonly accelerations: number;
  readonly decelerations: number;
  /** Time with an accepted position. */
  readonly seconds: number;
  /** Samples rejected as implausible. */
  readonly glitches: number;
  /** Balls only: the nearest present player at the current frame, and its distance. */
  readonly nearest?: string | null;
  readonly nearestDistance?: number;
  /** Players only: time as the nearest player within possessionRadius of a ball. */
  readonly possessionSeconds?: number;
}

/** One team's shape at the current frame, and its averages over the frames it was present. */
export interface TeamMotion {
  readonly id: string;
  readonly players: number;
  /** [x, z] */
  readonly centroid: readonly [number, number];
  readonly width: number;
  readonly depth: number;
  readonly meanDistance: number;
  readonly average: { readonly width: number; readonly depth: number; readonly meanDistance: number };
}

/** Seconds per ground cell: seconds[j][i] covers x in [min[0] + i*cell, ...), z in [min[1] + j*cell, ...). */
export interface MotionHeatmap {
  readonly rig: string;
  readonly cell: number;
  readonly min: readonly [number, number];
  readonly nx: number;
  readonly nz: number;
  readonly outsideSeconds: number;
  readonly seconds: readonly (readonly number[])[];
}

/** What snapshot() returns: the object `rigstream metrics` prints. */
export interface MotionSnapshot {
  readonly fps: number;
  /** Distinct frames fed. */
  readonly frames: number;
  readonly rigs: readonly RigMotion[];
  readonly teams: readonly TeamMotion[];
  /** Present when snapshot({ heatmap }) asked for it. */
  readonly heatmap?: MotionHeatmap;
}

/** Which extras a snapshot carries. */
export interface MotionSnapshotOptions {
  /** The rig whose heatmap to add (RigDecodeError BAD_VALUE when no such rig was fed). */
  heatmap?: string;
}

/**
 * Motion metrics computed in the decoder's WASM instance (decoder.createMetrics()): segments are
 * read in place, only the figures cross into JavaScript.
 */
export interface MotionMetrics {
  /** True once destroy() has run (or its decoder was destroyed). */
  readonly destroyed: boolean;
  /** Feeds a segment of the same decoder, in frame order. Throws RigDecodeError (BAD_FRAME_RANGE
   *  when it has no frame after those fed; INVALID_ARGUMENT for another decoder's segment, another
   *  fps or options that make no sense) or SegmentFreedError; an error changes nothing. */
  add(segment: Segment): void;
  /** The figures so far. */
  snapshot(options?: MotionSnapshotOptions): MotionSnapshot;
  /** The same as JSON text, byte for byte what the native `rigstream metrics` prints. */
  json(options?: MotionSnapshotOptions): string;
  /** The figures as numbers without JSON (about 20 times cheaper than snapshot(), for a table
   *  refreshed after every segment): the same doubles, bands by name. */
  figures(): MotionFigures;
  /** A rig's heatmap as numbers (seconds per cell, row j of the z cells at seconds[j * nx]): the
   *  figures of snapshot({ heatmap }).heatmap without writing the whole report; null when empty. */
  heatmap(rigId: string): { rig: string; cell: number; min: [number, number]; nx: number; nz: number;
    outsideSeconds: number; seconds: Float64Array } | null;
  /** The smoothed speed of a rig at each of its frames in the last add() (NaN where it had no
   *  accepted sample), copied; null when the rig was not in that segment. */
  speedTrace(rigId: string): { firstFrame: number; speeds: Float64Array } | null;
  /** Forgets every frame and rig (options stay). */
  reset(): void;
  /** Frees the C++ object; later calls throw SegmentFreedError. Idempotent. */
  destroy(): void;
  /** destroy(), for `using metrics = decoder.createMetrics()`. */
  [Symbol.dispose](): void;
}

/** A decoder bound to its own WebAssembly instance (from `await createDecoder()`). */
export interface Decoder {
  readonly variant: 'simd' | 'scalar';
  /** Segments decoded and not yet freed. */
  readonly liveSegments: number;
  /** Size of the WASM memory in bytes (grows, never shrinks). */
  readonly memoryBytes: number;
  readonly limits: Required<DecoderLimits>;
  /** Bytes allocated in the C heap (flat across decode/free cycles). */
  heapUsed(): number;
  /** Buffers handed back with release() and kept for the next toArrays() (at most 4). */
  readonly spareBuffers: number;
  /** Throws RigDecodeError for bad input; the decoder stays usable. */
  decode(input: SegmentInput, options?: DecodeOptions): Segment;
  /** Decodes each input and calls fn; each segment is freed when fn returns or throws. */
  decodeEach<T>(inputs: Iterable<SegmentInput>, fn: (segment: Segment, index: number) => T, options?: DecodeOptions): T[];
  /** Decodes each input into a copy; nothing stays in WASM memory. */
  decodeMany(inputs: Iterable<SegmentInput>, options?: DecodeOptions): SegmentArrays[];
  /** Hands a copy's buffer (or the copy) back: later toArrays() write into it instead of new
   *  memory (at most 4 are kept). Every view of it is detached (length 0) at once; an empty or
   *  detached buffer is ignored, and after destroy() nothing is taken. Throws a TypeError for
   *  anything else and for a buffer that cannot be detached (WebAssembly memory, a Buffer pool). */
  release(arrays: SegmentArrays | ArrayBuffer): void;
  /** Yields segments; each is freed when the next one is requested or the loop ends. */
  stream(inputs: AsyncIterable<SegmentInput> | Iterable<SegmentInput>, options?: DecodeOptions): AsyncGenerator<Segment, void, undefined>;
  /** Motion metrics over this decoder's segments (throws RigDecodeError for an unknown option). */
  createMetrics(options?: MotionMetricsOptions): MotionMetrics;
  /** Frees every live segment and metrics object, and the decoder. Idempotent. */
  destroy(): void;
  /** destroy(), for `using decoder = await createDecoder()`. */
  [Symbol.dispose](): void;
}

/** Loads the module (rejects with RigWasmLoadError when it cannot) and returns a decoder on this thread. */
export function createDecoder(options?: DecoderOptions): Promise<Decoder>;

/** A pool of decoder workers; results are transferred copies. */
export interface WorkerDecoder {
  readonly variant: 'simd' | 'scalar';
  /** Number of workers. */
  readonly size: number;
  /** Decodes waiting or running in the workers. */
  readonly pending: number;
  /** Decodes waiting or running in each worker, in worker order (how the load is spread). */
  readonly pendingPerWorker: readonly number[];
  /** Decodes in the least busy worker. `transfer: true` hands an ArrayBuffer input (or a
   *  Uint8Array spanning its buffer) over instead of copying it. Rejects with RigDecodeError. */
  decode(input: SegmentInput, options?: DecodeOptions & { transfer?: boolean }): Promise<SegmentArrays>;
  /** Hands a result's buffer (or the result) back: later results are written into it instead of
   *  new memory. Every view of it is detached (length 0) at once; an empty or detached buffer is
   *  ignored, and after terminate() nothing is taken. Throws a TypeError for anything else and
   *  for a buffer that cannot be detached. */
  release(arrays: SegmentArrays | ArrayBuffer): void;
  /** Stops the workers; pending and later decodes reject with SegmentFreedError. */
  terminate(): void;
}

/** Starts the pool (rejects with RigWorkerError when a worker cannot start). */
export function createWorkerDecoder(options?: WorkerDecoderOptions): Promise<WorkerDecoder>;

/** Shape sampleRig needs: a live Rig or any copy. */
export type SampleableRig = Pick<RigInfo, 'startFrame' | 'endFrame' | 'numRot' | 'numOff' | 'numLen'> & RigFields;

/** How many values each field of a rig holds, from its frame range and counts (docs/format.md,
 *  "Frames and counts"): loc 3 per frame, boneRot 4 per joint per frame, boneOff 3 per offset per
 *  frame, boneLen numLen. */
export const FIELD_VALUES: Readonly<Record<FieldName,
  (rig: Pick<RigInfo, 'startFrame' | 'endFrame' | 'numRot' | 'numOff' | 'numLen'>) => number>>;

/** The pose of a rig at an absolute, possibly fractional frame (see Rig.sample). */
export function sampleRig(rig: SampleableRig, frame: number, out?: RigPose): RigPose;

/** The sampling kernel: between frame index ia of a and ib of b (another segment's copy of the
 *  same rig, or a itself) at weight t in [0, 1], into out (createPose(a)). Returns out. */
export function samplePair(a: SampleableRig, ia: number, b: SampleableRig, ib: number, t: number, out: RigPose): RigPose;

/** A pose buffer sized for `rig`, for sampleRig and samplePair. */
export function createPose(rig: Pick<RigInfo, 'numRot' | 'numOff' | 'numLen'>): RigPose;

type QuatArray = ArrayLike<number> & { [index: number]: number };

/** Slerp of a[ai..] and b[bi..] (xyzw) at t, shorter arc, normalised result into out[oi..]. */
export function slerpQuat(a: ArrayLike<number>, ai: number, b: ArrayLike<number>, bi: number, t: number, out: QuatArray, oi: number): void;

/** Normalises q[qi..] into out[oi..]; a zero quaternion gives the identity. */
export function normalizeQuat(q: ArrayLike<number>, qi: number, out: QuatArray, oi: number): void;

/** True when the engine validates WASM SIMD (what createDecoder uses to pick the variant). */
export function simdSupported(): boolean;
