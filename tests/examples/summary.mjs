// The numbers the example apps report about a decoded segment (examples/*/main.js, rigSummary and
// segmentSummary), computed here for the native decoder's and Node's results so they compare
// directly. `rigs[i].loc` / `boneRot` may be typed arrays or plain arrays of float32 values.

function rigSummary(rig) {
  const loc = Array.from(rig.loc);
  return {
    id: rig.id, type: rig.type, name: rig.name, startFrame: rig.startFrame, endFrame: rig.endFrame,
    frameCount: rig.frameCount ?? rig.endFrame - rig.startFrame + 1,
    numRot: rig.numRot, numOff: rig.numOff, numLen: rig.numLen,
    loc: loc.slice(0, 3),
    boneRot: Array.from(rig.boneRot).slice(0, 4),
    locSum: loc.reduce((sum, value) => sum + value, 0),  // same order as the apps: equal bit for bit
  };
}

export function segmentSummary(segment) {
  return {
    version: segment.version, startFrame: segment.startFrame, endFrame: segment.endFrame, fps: segment.fps,
    rigCount: segment.rigs.length, rigs: segment.rigs.map(rigSummary),
  };
}
