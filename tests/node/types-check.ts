// Compile-only check of the hand-written types (tools/test-js.sh runs tsc --noEmit --strict on it):
// it uses the API the way callers do, through the package's exports map.
import {
  createDecoder, createWorkerDecoder, sampleRig, slerpQuat, normalizeQuat, simdSupported,
  RigDecodeError, SegmentFreedError,
} from 'rigstream';
import type { Decoder, Segment, Rig, RigArrays, SegmentArrays, RigPose, RigErrorCode, DecoderOptions } from 'rigstream';
import type { WorkerRequest, WorkerReply } from 'rigstream/worker';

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
    const arrays: SegmentArrays = segment.toArrays();
    total += copy.numRot + arrays.buffer.byteLength + (segment.rig('x')?.numOff ?? 0);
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
  decoder.destroy();
  const worker = await createWorkerDecoder({ simd: false });
  const fromWorker: SegmentArrays = await worker.decode(bytes.buffer as ArrayBuffer, { transfer: true });
  await worker.terminate();
  const q = new Float32Array(4);
  slerpQuat([0, 0, 0, 1], 0, q, 0, 0.5, q, 0);
  normalizeQuat(q, 0, q, 0);
  const request: WorkerRequest = { id: 1, op: 'decode', input: text };
  const reply: WorkerReply = { id: 1, ok: false, error: { name: 'RigDecodeError', message: '' } };
  return total + lengths.length + copies.length + fromWorker.rigs.length + request.id + reply.id;
}

void use;
