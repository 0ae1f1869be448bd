// How many values each float field of a rig holds, from the rig's frame range and counts
// (docs/format.md, "Frames and counts"): the decoder needs it to tell whether a field left out had
// values, the pool to check a worker's reply, sampling and clips to check a rig's arrays.
const frames = (rig) => rig.endFrame - rig.startFrame + 1;

/** FIELD_VALUES[field](rig): the values `field` holds for a rig { startFrame, endFrame, numRot, numOff, numLen }. */
export const FIELD_VALUES = Object.freeze({
  loc: (rig) => frames(rig) * 3,
  boneRot: (rig) => frames(rig) * rig.numRot * 4,
  boneOff: (rig) => frames(rig) * rig.numOff * 3,
  boneLen: (rig) => rig.numLen,
});
