// Types of `rigstream/worker` (dist/worker.js, dist/worker-node.js): a module worker entry with no
// exports. createWorkerDecoder() of 'rigstream' starts it; the protocol (worker-serve.js) is:
import type { DecodeOptions, DecoderOptions, RigError, SegmentInput, WasmModule } from './index.js';

export type WorkerRequest =
  | { id: number; op: 'init'; module: WasmModule; variant: 'simd' | 'scalar'; options?: Pick<DecoderOptions, 'limits' | 'strictVersion'> }
  | { id: number; op: 'decode'; input: SegmentInput; options?: DecodeOptions; spares?: ArrayBuffer[]; returnInput?: boolean };

/**
 * A decode's result on the wire: the SegmentArrays of the segment as its one buffer (transferred)
 * plus the header and the C rig table as numbers and two strings (layout: dist/packed.js),
 * cheaper than the structured clone of the object graph. createWorkerDecoder()'s decode()
 * resolves to the SegmentArrays made from it.
 */
export interface PackedSegmentArrays {
  buffer: ArrayBuffer;
  /** startFrame, endFrame, fps, then one row per rig in the columns of RIG_TABLE. */
  numbers: Float64Array;
  /** [version, every rig's id, type and name as one text, cut by the rows' string lengths]. */
  strings: [string, string];
  errors: RigError[];
}

export type WorkerReply =
  | {
      id: number; ok: true; result: { variant: 'simd' | 'scalar' } | PackedSegmentArrays;
      /** The request's input buffer, handed back (transferred) when it set `returnInput`. */
      input?: ArrayBuffer;
    }
  | {
      id: number; ok: false; error: { name: string; code?: string; path?: string; detail?: string; message: string };
      /** As on success: the input buffer of a request that set `returnInput`. */
      input?: ArrayBuffer;
    };
