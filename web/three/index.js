// rigstream/three: three.js loader, models and player for rig JSON segment streams.
export { RigLoader, RigLoadError } from './loader.js';
export { SegmentTimeline } from './timeline.js';
export { parseManifest, ManifestError, MAX_MANIFEST_SEGMENTS } from './manifest.js';
export { RigPlayer, liveControl } from './player.js';
export { HumanoidModel, BallModel, GenericRigModel, MAX_GENERIC_POINTS, createRigModel, createHumanoid, colorForId } from './models.js';
export { HumanoidBatch, BatchedHumanoid } from './humanoid-batch.js';
export { toAnimationClip } from './clip.js';
export {
  HUMANOID_JOINTS, HUMANOID_PARENTS, HUMANOID_REST_ROTATIONS, HUMANOID_JOINT_COUNT,
  DEFAULT_BONE_LENGTHS, DEFAULT_OFFSETS, OFFSET_JOINTS, isHumanoidRig, isBallRig, boneLengthsOf,
  offsetJointPosition, worldRotations,
} from './skeleton.js';
// Sampling is the decoder package's (one kernel for rig.sample, the player and clips): import
// sampleRig, samplePair, createPose, slerpQuat and normalizeQuat from 'rigstream'.
