// Compile-only check of the hand-written types (tools/test-js.sh runs tsc --noEmit --strict on it):
// it uses the API the way callers do, through the package's exports map.
import {
  createDecoder, createWorkerDecoder, sampleRig, samplePair, createPose, slerpQuat, normalizeQuat, simdSupported,
  RigDecodeError, SegmentFreedError, ERROR_CODES, DEFAULT_LIMITS, HUMANOID_JOINTS, FIELD_VALUES,
} from 'rigstream';
import type { Decoder, Segment, Rig, RigArrays, SegmentArrays, RigPose, RigErrorCode, DecoderOptions, ErrorCodeName } from 'rigstream';
import type { DecodeOptions, FieldName, RigError } from 'rigstream';
import type { MotionMetrics, MotionMetricsOptions, MotionSnapshot, RigMotion, TeamMotion, MetricsOptionName } from 'rigstream';
import * as inline from 'rigstream/inline';
import type { WorkerRequest, WorkerReply, PackedSegmentArrays } from 'rigstream/worker';
import { RigLoader, RigLoadError, RigPlayer, SegmentTimeline, parseManifest, toAnimationClip } from 'rigstream/three';
import type { PlainSegment, PlayerState, DecoderLimits, RigLoadErrorCode } from 'rigstream/three';
import { RigDashboard } from 'rigstream/dashboard';
import type { DashboardState, RigDashboardOptions } from 'rigstream/dashboard';

async function dashboard(element: HTMLElement, decoder: Decoder): Promise<number> {
  const options: RigDashboardOptions = { decoder, pitch: { length: 100 }, viewerUrl: null, metrics: { teams: { 'home-1': 'subs' }, heatmapBounds: [-60, -40, 60, 40] } };
  const board = new RigDashboard(element, options);
  await board.load('/match/manifest.json');
  board.select('home-7', true);
  board.setHeatmap('home');
  const state: DashboardState = board.state();
  board.dispose();
  return state.rigs.reduce((sum, rig) => sum + rig.highSpeedDistance + (rig.team ?? '').length, state.frame) + state.teams.length;
}
void dashboard;

async function use(bytes: Uint8Array, text: string): Promise<number> {
  const options: DecoderOptions = { simd: simdSupported(), limits: { maxRigs: 30, maxJsonDepth: 16 }, strictVersion: true };
  const decoder: Decoder = await createDecoder(options);
  const variant: 'simd' | 'scalar' = decoder.variant;
  let total = variant.length + decoder.memoryBytes + decoder.heapUsed() + decoder.limits.maxFrames;
  try {
    const segment: Segment = decoder.decode(bytes);
    const rig: Rig = segment.rigs[0];
    const loc: Float32Array = rig.loc;
    total += loc.length + rig.boneRot.length + rig.boneOff[0] + rig.boneLen.length + rig.frameCount;
    const pose: RigPose = rig.sample(segment.startFrame + 0.5);
    sampleRig(rig, 3, pose);
    const copy: RigArrays = rig.copy();
    const expectedRot: number = FIELD_VALUES.boneRot(copy);
    const arrays: SegmentArrays = segment.toArrays();
    total += copy.numRot + expectedRot + arrays.buffer.byteLength + (segment.rig('x')?.numOff ?? 0);
    const only: DecodeOptions = { fields: ['loc'], rigs: { types: ['ball'] }, partial: true };
    const dashboard: Segment = decoder.decode(bytes, only);
    const fields: readonly FieldName[] = dashboard.rigs[0].fields;
    const errors: readonly RigError[] = dashboard.errors;
    const firstCode: RigErrorCode | undefined = errors[0]?.code;
    total += fields.length + (dashboard.rigs[0].has('boneRot') ? 1 : 0) + (firstCode?.length ?? 0);
    total += decoder.decodeMany([bytes], { rigs: ['p1'] }).length + (arrays.errors?.length ?? 0);
    decoder.release(arrays);
    total += decoder.spareBuffers;
    dashboard.free();
    segment.free();
    const freed: boolean = segment.freed;
    total += freed ? 1 : 0;
  } catch (error) {
    if (error instanceof RigDecodeError) {
      const code: RigErrorCode = error.code;
      const path: string = error.path;
      total += code.length + path.length;
    } else if (error instanceof SegmentFreedError) {
      const code: 'SEGMENT_FREED' = error.code;
      total += code.length;
    }
  }
  const lengths: number[] = decoder.decodeEach([text, bytes.buffer], (s) => s.rigs.length);
  const copies: SegmentArrays[] = decoder.decodeMany([text]);
  for await (const s of decoder.stream([text])) total += s.rigs.length;
  {
    const name: MetricsOptionName = 'smoothingSeconds';
    const options: MotionMetricsOptions = { [name]: 0.5, heatmapCell: 2 };
    using metrics: MotionMetrics = decoder.createMetrics(options);
    const segment = decoder.decode(text);
    metrics.add(segment);
    const snap: MotionSnapshot = metrics.snapshot({ heatmap: 'ball' });
    const rig: RigMotion | undefined = snap.rigs[0];
    const team: TeamMotion | undefined = snap.teams[0];
    const walked: number = rig ? rig.bands.walk + rig.bandSeconds.sprint : 0;
    const teamName: string | null = rig ? rig.team : null;
    total += walked + (team ? team.centroid[0] + team.average.width : 0) + (teamName?.length ?? 0);
    total += (snap.heatmap?.seconds[0]?.[0] ?? 0) + metrics.json().length + (metrics.destroyed ? 1 : 0);
    metrics.reset();
    segment.free();
  }
  decoder.destroy();
  const worker = await createWorkerDecoder({ simd: false, workers: 2, workerUrl: new URL('./w.js', 'http://h/') });
  const fromWorker: SegmentArrays = await worker.decode(bytes.buffer as ArrayBuffer, { transfer: true });
  const locOnly: SegmentArrays = await worker.decode(text, { fields: ['loc'], rigs: ['p1'], partial: true });
  total += worker.size + worker.pending + fromWorker.rigs.length + (locOnly.rigs[0].fields?.length ?? 0);
  worker.release(fromWorker);
  worker.release(locOnly.buffer);
  worker.terminate();
  {
    using scoped = await inline.createDecoder({ wasmUrl: 'rigstream-simd.wasm' });
    using segment = scoped.decode(text);
    const pose: RigPose = createPose(segment.rigs[0]);
    samplePair(segment.rigs[0], 0, segment.rigs[0], 1, 0.5, pose);
    const name: ErrorCodeName = ERROR_CODES[13];
    total += pose.loc[0] + name.length + DEFAULT_LIMITS.maxFrames + HUMANOID_JOINTS.length;
  }
  const q = new Float32Array(4);
  slerpQuat([0, 0, 0, 1], 0, q, 0, 0.5, q, 0);
  normalizeQuat(q, 0, q, 0);
  const request: WorkerRequest = { id: 1, op: 'decode', input: text, returnInput: false };
  const reply: WorkerReply = { id: 1, ok: false, error: { name: 'RigDecodeError', message: '' } };
  const packed: PackedSegmentArrays = { buffer: new ArrayBuffer(0), numbers: new Float64Array(3), strings: ['0.3.0', ''], errors: [] };
  const decoded: WorkerReply = { id: 2, ok: true, result: packed, input: new ArrayBuffer(8) };
  return total + lengths.length + copies.length + fromWorker.rigs.length + request.id + reply.id + decoded.id;
}

async function useThree(bytes: Uint8Array): Promise<number> {
  const limits: DecoderLimits = { maxFrames: 600, maxInputBytes: 1 << 20 };
  const loader = new RigLoader(undefined, { worker: false, limits });
  loader.setDecoder(await createWorkerDecoder({ workers: 2 }));
  let total = loader.maxSegmentBytes + (loader.limits.maxFrames ?? 0);
  loader.load('a.json', (s) => { total += s.rigs.length; loader.release(s); }, (p: ProgressEvent) => { total += p.loaded; });
  try {
    const segment: PlainSegment = await loader.parseAsync(bytes);
    total += segment.rigs[0].boneRot.length;
    const clip = toAnimationClip(segment, segment.rigs[0].id, { fps: segment.fps });
    total += clip.duration;
  } catch (error) {
    if (error instanceof RigLoadError) {
      const code: RigLoadErrorCode = error.code;
      total += code.length + error.path.length + error.url.length;
    }
  }
  const player = new RigPlayer({ loader, loop: true, maxRigs: 64 });
  player.addEventListener('segmenterror', (event) => { total += event.detail.startFrame + event.detail.url.length; });
  player.addEventListener('rigadded', (event) => { total += event.detail.id.length; });
  const own = new RigPlayer({ wasmUrl: '/rigstream-simd.wasm', workers: 2, limits });
  own.dispose();
  await player.load('segment.json');
  const state: PlayerState = player.state();
  const timeline = new SegmentTimeline(loader, { maxCachedSegments: 8 });
  total += state.rigs.length + timeline.cachedCount + parseManifest({}, 'http://h/').segments.length;
  player.dispose();
  loader.dispose();
  return total;
}

void use;
void useThree;
