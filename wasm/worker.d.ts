// Types of `rigstream/worker` (dist/worker.js): a module worker entry with no exports. Start it
// with createWorkerDecoder() from 'rigstream', or post these messages to it yourself.
import type { DecoderOptions, SegmentArrays, SegmentInput } from './index.js';

export type WorkerRequest =
  | { id: number; op: 'init'; options?: Omit<DecoderOptions, 'wasmBinary' | 'wasmModule'> }
  | { id: number; op: 'decode'; input: SegmentInput };

export type WorkerReply =
  | { id: number; ok: true; result: { variant: 'simd' | 'scalar' } | SegmentArrays }
  | { id: number; ok: false; error: { name: string; code?: string; path?: string; detail?: string; message: string } };
