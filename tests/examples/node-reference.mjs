// Run by tests/examples/run.mjs from a folder where the packed rigstream is installed, as a Node
// user of the package would import it: decodes data/segment.json and poses every rig of the
// stream at the given frames with the package's own forward kinematics (rig.pose).
// Usage: node node-reference.mjs DATA_DIR FRAME...   Prints JSON {variant, summary, poses}.
import fs from 'node:fs';
import path from 'node:path';
import { createDecoder } from 'rigstream';
import { segmentSummary } from './summary.mjs';

const [dataDir, ...frameArgs] = process.argv.slice(2);
const decoder = await createDecoder();
const read = (name) => fs.readFileSync(path.join(dataDir, name));

function decodeSummary(name) {
  const segment = decoder.decode(read(name));
  try {
    return segmentSummary(segment);
  } finally {
    segment.free();
  }
}

// Joint positions of one rig at `frame`: 20 for a humanoid (rig.pose), the root for a ball.
function jointsOf(rig, frame) {
  const flat = rig.numRot === 20 ? rig.pose(frame).positions : rig.loc.subarray((frame - rig.startFrame) * 3, (frame - rig.startFrame) * 3 + 3);
  const joints = [];
  for (let i = 0; i < flat.length; i += 3) joints.push([flat[i], flat[i + 1], flat[i + 2]]);
  return joints;
}

function posesAt(manifest, frame) {
  const entry = manifest.segments.find((s) => s.startFrame <= frame && frame <= s.endFrame);
  if (!entry) throw new Error(`no segment of the manifest holds frame ${frame}`);
  const segment = decoder.decode(read(entry.uri));
  try {
    const poses = {};
    for (const rig of segment.rigs) {
      if (rig.startFrame <= frame && frame <= rig.endFrame) poses[rig.id] = jointsOf(rig, frame);
    }
    return poses;
  } finally {
    segment.free();
  }
}

const manifest = JSON.parse(read('manifest.json'));
const poses = Object.fromEntries(frameArgs.map(Number).map((frame) => [frame, posesAt(manifest, frame)]));
process.stdout.write(JSON.stringify({ variant: decoder.variant, summary: decodeSummary('segment.json'), poses }));
