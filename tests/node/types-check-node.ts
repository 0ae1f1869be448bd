// Compile-only check that the decoder's types need no DOM lib: a Node.js project with
// `--lib es2022 --types node` (tsconfig-node.json) uses the package's main API.
import { createDecoder, createWorkerDecoder, sampleRig, RigDecodeError } from 'rigstream';
import type { Segment, SegmentArrays, RigPose, MotionMetrics, MotionSnapshot } from 'rigstream';
import { readFile } from 'node:fs/promises';

async function run(file: string): Promise<number> {
  const bytes = await readFile(file);
  const decoder = await createDecoder({ wasmBinary: await readFile('rigstream-simd.wasm') });
  let total = 0;
  try {
    using segment: Segment = decoder.decode(bytes);
    const pose: RigPose = sampleRig(segment.rigs[0], segment.startFrame);
    total += pose.loc[0];
  } catch (error) {
    if (error instanceof RigDecodeError) total += error.code.length;
  }
  const pool = await createWorkerDecoder({ workers: 2 });
  const copy: SegmentArrays = await pool.decode(bytes);
  pool.terminate();
  {
    const metrics: MotionMetrics = decoder.createMetrics({ sprintSpeed: 6.5 });
    const segment = decoder.decode(bytes);
    metrics.add(segment);
    const snap: MotionSnapshot = metrics.snapshot();
    total += snap.fps + snap.frames + (snap.rigs[0]?.distance ?? 0);
    metrics.destroy();
  }
  decoder.destroy();
  return total + copy.rigs.length;
}

void run;
