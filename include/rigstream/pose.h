// rigstream/pose.h — humanoid pose maths: the skeleton (docs/skeleton.md), sampling between
// frames, forward kinematics and skinning matrices.
//
// These tables are the one copy of the skeleton: tools/gen/js_constants.cpp prints them for the
// JavaScript player, so a change here reaches it without retyping.
//
// Everything here works on plain float arrays (quaternions as x,y,z,w; vectors as x,y,z;
// matrices as 16 floats, column-major as WebGL and three.js expect), so the same functions can be
// exported through a C ABI from the WASM build and called on typed-array views. No allocation,
// no exceptions. Non-finite or zero quaternions are treated as the identity, so hostile decoded
// data poses a rig oddly but never produces NaN from a zero-length normalisation.
#pragma once

#include <cstddef>
#include <cstdint>

namespace rigstream {
namespace pose {

constexpr int kJointCount = 20;   // humanoid rotations, seed order
constexpr int kOffsetCount = 4;   // humanoid boneOff entries: r hip, l hip, r shoulder, l shoulder
constexpr int kMatrixFloats = 16;

// Joint indices in the seed's order.
enum Joint : int {
  kPelvis = 0, kRHip, kRKnee, kRAnkle, kRToeBase, kLHip, kLKnee, kLAnkle, kLToeBase,
  kSpine2, kSpine3, kSpine4, kRShoulder, kRElbow, kRWrist, kLShoulder, kLElbow, kLWrist,
  kBaseNeck, kBaseHead
};

// Parent of each joint (-1 for the pelvis).
extern const int8_t kParents[kJointCount];

// The seed's joint name ("pelvis", "rHip", ..., "baseHead"); "" outside 0..19.
const char* joint_name(int joint) noexcept;

// Rest (T-pose) rotation R_i of a joint relative to its parent, as x,y,z,w. Identity outside 0..19.
void rest_rotation(int joint, float out_xyzw[4]) noexcept;

// The model's default bone lengths in metres (len_i: the bone that starts at joint i), used
// when a rig has no boneLen. A 1.80 m adult.
extern const float kDefaultBoneLength[kJointCount];

// The model's default offsets: hips (0 right, 1 left) in the pelvis frame W_0, shoulders
// (2 right, 3 left) in the spine4 frame W_11 (docs/skeleton.md, "Positions").
extern const float kDefaultOffset[kOffsetCount][3];

// Per boneOff entry k: the joint it places, the joint whose world rotation W frames the default
// offset d_k, and the joint whose position it is added to. P_joint = P_base + boneOff[k], or
// P_base + W_frame * d_k without offsets: hips hang from the pelvis, shoulders from baseNeck in
// the spine4 frame.
inline constexpr int8_t kOffsetJoint[kOffsetCount] = {kRHip, kLHip, kRShoulder, kLShoulder};
inline constexpr int8_t kOffsetFrameJoint[kOffsetCount] = {kPelvis, kPelvis, kSpine4, kSpine4};
inline constexpr int8_t kOffsetBaseJoint[kOffsetCount] = {kPelvis, kPelvis, kBaseNeck, kBaseNeck};

// The boneOff entry that places `joint`, or -1 for a joint placed along its parent's bone
// (P_j = P_parent + W_parent * len_parent * kBoneAxis).
int offset_index(int joint) noexcept;

// Every bone runs along +Y of its joint's frame.
inline constexpr float kBoneAxis[3] = {0, 1, 0};

// The order forward kinematics places joints in, so that every position's inputs come first:
// baseNeck (18) before the shoulders (12, 15) that hang from it.
inline constexpr int8_t kPositionOrder[kJointCount] = {
    0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 18, 19, 12, 13, 14, 15, 16, 17};

// Unit quaternion of `in`; the identity when `in` is zero-length or not finite. in may equal out.
void normalize_quat(const float in[4], float out[4]) noexcept;

// Spherical interpolation from a to b (both normalised first) at t in [0,1], taking the shorter
// arc (b is negated when the dot product is negative: q and -q are the same rotation).
// Falls back to normalised linear interpolation when a and b are nearly equal.
void slerp(const float a[4], const float b[4], float t, float out[4]) noexcept;

// One rig at one frame: borrowed pointers into decoded arrays.
struct RigFrame {
  const float* loc = nullptr;  // 3 floats, required
  const float* rot = nullptr;  // 20 quaternions (80 floats), required
  const float* off = nullptr;  // 4 world-space offsets (12 floats), or nullptr for model defaults
  const float* len = nullptr;  // 20 bone lengths, or nullptr for model defaults
};

// Forward kinematics (docs/skeleton.md): world rotations W_i (x,y,z,w; optional, nullptr to skip)
// and joint positions P_i (x,y,z) of the 20 joints. Returns false (writing nothing) when loc or
// rot is null.
bool forward_kinematics(const RigFrame& frame, float positions[kJointCount * 3],
                        float world_rotations[kJointCount * 4]) noexcept;

// The same for `count` rigs stored back to back: loc count*3, rot count*80, off count*12 or
// nullptr, len count*20 or nullptr; positions count*60, world_rotations count*80 or nullptr.
bool forward_kinematics_batch(size_t count, const float* loc, const float* rot, const float* off,
                              const float* len, float* positions, float* world_rotations) noexcept;

// Inverse of the rotation part of forward_kinematics: local q_i = R_i^-1 * W_parent^-1 * W_i
// for 20 world rotations (x,y,z,w, normalised first). local may not alias world.
void local_from_world(const float world[kJointCount * 4], float local[kJointCount * 4]) noexcept;

// One field track of a rig over its frames (frame-major, as decoded).
struct RigTrack {
  uint64_t frames = 0;
  uint32_t numRot = 0, numOff = 0;
  const float* loc = nullptr;  // frames*3
  const float* rot = nullptr;  // frames*numRot*4 (may be null when numRot == 0)
  const float* off = nullptr;  // frames*numOff*3 (may be null when numOff == 0)
  // How many leading offsets of each frame sample() writes (min with numOff): a caller that needs
  // only the 4 humanoid offsets of a rig with more samples them without a buffer for the rest.
  uint32_t offSampled = UINT32_MAX;
};

// Samples a track at fractional frame `t` (0 = its first frame), clamped to [0, frames-1]:
// loc and offsets interpolate linearly, rotations with slerp. Outputs: loc 3, rot numRot*4,
// off min(numOff, offSampled)*3 (each may be null to skip). Returns false when frames == 0, loc
// is null, a non-empty field has a null pointer, or t is NaN.
bool sample(const RigTrack& track, double t, float* out_loc, float* out_rot, float* out_off) noexcept;

// The model's bind pose (T-pose, pelvis at the origin) as 20 world matrices, for bone lengths
// `len` (nullptr: defaults). Offsets are the model defaults.
void bind_matrices(const float* len, float out[kJointCount * kMatrixFloats]) noexcept;

// Inverses of bind_matrices (rigid transforms, inverted exactly).
void inverse_bind_matrices(const float* len, float out[kJointCount * kMatrixFloats]) noexcept;

// Skinning matrices for `count` rigs: out[r*320 + j*16 ...] = World_j(rig r) * inverse_bind_j,
// where World_j = translate(P_j) * rotate(W_j) from forward_kinematics. `inverse_bind` holds 20
// matrices shared by all rigs. Rigs whose loc or rot is null get identity matrices.
void skinning_matrices(const RigFrame* rigs, size_t count, const float* inverse_bind,
                       float* out) noexcept;

}  // namespace pose
}  // namespace rigstream
