// Types of the `rigstream` package entry (dist/index.js). Hand-written; checked by
// `tsc --noEmit --strict` in tools/test-js.sh.

/** Names of the C++ error codes (rigstream::ErrorCode, error_code_name()). */
export type RigErrorCode =
  | 'INPUT_TOO_LARGE' | 'JSON_SYNTAX' | 'MISSING_KEY' | 'WRONG_TYPE' | 'BAD_VALUE'
  | 'UNSUPPORTED_VERSION' | 'BAD_FRAME_RANGE' | 'COUNT_MISMATCH' | 'LIMIT_EXCEEDED'
  | 'BASE64_INVALID' | 'ZFP_BAD_MAGIC' | 'ZFP_BAD_HEADER' | 'ZFP_TRUNCATED'
  | 'ZFP_TRAILING_DATA' | 'OUT_OF_MEMORY' | 'INVALID_ARGUMENT';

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

/** The keys of DecoderLimits, for validating configuration before a decoder exists. */
export const LIMIT_NAMES: readonly (keyof DecoderLimits)[];

export interface DecoderOptions {
  /** Force the SIMD (true) or scalar (false) module; default: SIMD where the engine validates it. */
  simd?: boolean;
  limits?: DecoderLimits;
  /** false accepts any "version" string (default true: only 0.3.x). */
  strictVersion?: boolean;
  /** Where the .wasm file is (default: next to the package's JS). */
  wasmUrl?: string | URL;
  /** The .wasm bytes, or an already compiled module, instead of fetching. */
  wasmBinary?: BufferSource;
  wasmModule?: WebAssembly.Module;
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

/** A rig copied out of WASM memory: safe to keep, post or transfer. */
export interface RigArrays extends RigInfo, RigFields {}

/** A segment copied out of WASM memory (segment.toArrays(), decodeMany, the worker). */
export interface SegmentArrays {
  readonly version: string;
  readonly startFrame: number;
  readonly endFrame: number;
  readonly fps: number;
  readonly rigs: RigArrays[];
  /** The one buffer all rig arrays view (transfer it to move the whole copy). */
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
  /** A copy that outlives the segment. */
  copy(): RigArrays;
  /** The pose at an absolute, possibly fractional frame (clamped to the rig's range). */
  sample(frame: number, out?: RigPose): RigPose;
  /** Forward kinematics in WASM (humanoids only: numRot 20); throws RigDecodeError otherwise. */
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
  /** True once free() has run. */
  readonly freed: boolean;
  /** The rig with this id. */
  rig(id: string): Rig | undefined;
  /** Copies every rig into one new ArrayBuffer. */
  toArrays(): SegmentArrays;
  /** Releases the WASM memory and detaches outstanding views. Idempotent. */
  free(): void;
  toJSON(): Omit<SegmentArrays, 'buffer'>;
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
  /** Throws RigDecodeError for bad input; the decoder stays usable. */
  decode(input: SegmentInput): Segment;
  /** Decodes each input and calls fn; each segment is freed when fn returns or throws. */
  decodeEach<T>(inputs: Iterable<SegmentInput>, fn: (segment: Segment, index: number) => T): T[];
  /** Decodes each input into a copy; nothing stays in WASM memory. */
  decodeMany(inputs: Iterable<SegmentInput>): SegmentArrays[];
  /** Yields segments; each is freed when the next one is requested or the loop ends. */
  stream(inputs: AsyncIterable<SegmentInput> | Iterable<SegmentInput>): AsyncGenerator<Segment, void, undefined>;
  /** Frees every live segment and the decoder. Idempotent. */
  destroy(): void;
}

export function createDecoder(options?: DecoderOptions): Promise<Decoder>;

/** Decoding in a module worker; results are transferred copies. */
export interface WorkerDecoder {
  readonly variant: 'simd' | 'scalar';
  /** `transfer: true` hands an ArrayBuffer input over instead of copying it. */
  decode(input: SegmentInput, options?: { transfer?: boolean }): Promise<SegmentArrays>;
  terminate(): Promise<number> | void;
}

export function createWorkerDecoder(
  options?: Omit<DecoderOptions, 'wasmBinary' | 'wasmModule'> & { workerUrl?: string | URL },
): Promise<WorkerDecoder>;

/** Shape sampleRig needs: a live Rig or any copy. */
export type SampleableRig = Pick<RigInfo, 'startFrame' | 'endFrame' | 'numRot' | 'numOff' | 'numLen'> & RigFields;

/** The pose of a rig at an absolute, possibly fractional frame (see Rig.sample). */
export function sampleRig(rig: SampleableRig, frame: number, out?: RigPose): RigPose;

type QuatArray = ArrayLike<number> & { [index: number]: number };

/** Slerp of a[ai..] and b[bi..] (xyzw) at t, shorter arc, normalised result into out[oi..]. */
export function slerpQuat(a: ArrayLike<number>, ai: number, b: ArrayLike<number>, bi: number, t: number, out: QuatArray, oi: number): void;

/** Normalises q[qi..] into out[oi..]; a zero quaternion gives the identity. */
export function normalizeQuat(q: ArrayLike<number>, qi: number, out: QuatArray, oi: number): void;

/** True when the engine validates WASM SIMD (what createDecoder uses to pick the variant). */
export function simdSupported(): boolean;
