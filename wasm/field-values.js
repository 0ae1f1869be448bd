// How many values each float field of a rig holds, from the rig's counts (docs/format.md, "Frames
// and counts"): the decoder needs it to tell whether a field left out had values, and the pool to
// check a worker's reply.
export const FIELD_VALUES = Object.freeze({
  loc: (rig) => rig.frameCount * 3,
  boneRot: (rig) => rig.frameCount * rig.numRot * 4,
  boneOff: (rig) => rig.frameCount * rig.numOff * 3,
  boneLen: (rig) => rig.numLen,
});
