// What every entry point (index.js, node.js, inline.js) exports besides createDecoder and
// createWorkerDecoder: the classes' errors, sampling, and the tables generated from the C++ core.
export { RigDecodeError, SegmentFreedError } from './core.js';
export { simdSupported } from './runtime.js';
export { sampleRig, samplePair, createPose, slerpQuat, normalizeQuat } from './sample.js';
export { FIELD_VALUES } from './field-values.js';
export {
  ERROR_CODES, LIMIT_NAMES, DEFAULT_LIMITS, FIELD_NAMES,
  HUMANOID_JOINTS, HUMANOID_PARENTS, HUMANOID_JOINT_COUNT, HUMANOID_REST_ROTATIONS,
  DEFAULT_BONE_LENGTHS, DEFAULT_OFFSETS, OFFSET_JOINTS, OFFSET_FRAME_JOINTS, OFFSET_BASE_JOINTS,
  RIG_FIGURES, TEAM_FIGURES,
} from './constants.js';
