// Types of `rigstream/worker` (dist/worker.js, dist/worker-node.js): a module worker entry with no
// exports. createWorkerDecoder() of 'rigstream' starts it; the protocol (worker-serve.js) is:
import type { DecodeOptions, DecoderOptions, SegmentArrays, SegmentInput, WasmModule } from './index.js';

export type WorkerRequest =
  | { id: number; op: 'init'; module: WasmModule; variant: 'simd' | 'scalar'; options?: Pick<DecoderOptions, 'limits' | 'strictVersion'> }
  | { id: number; op: 'decode'; input: SegmentInput; options?: DecodeOptions };

export type WorkerReply =
  | { id: number; ok: true; result: { variant: 'simd' | 'scalar' } | SegmentArrays }
  | { id: number; ok: false; error: { name: string; code?: string; path?: string; detail?: string; message: string } };
