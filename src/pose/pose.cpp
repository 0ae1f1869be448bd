// Humanoid pose maths (rigstream/pose.h) with GLM. Formulas: docs/skeleton.md.
#include "rigstream/pose.h"

#include <cmath>

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>

namespace rigstream {
namespace pose {
namespace {

constexpr float kPi = 3.14159265358979323846f;

glm::quat load_quat(const float* q) { return glm::quat(q[3], q[0], q[1], q[2]); }  // glm: (w,x,y,z)
void store_quat(const glm::quat& q, float* out) {
  out[0] = q.x; out[1] = q.y; out[2] = q.z; out[3] = q.w;
}
glm::vec3 load_vec(const float* v) { return glm::vec3(v[0], v[1], v[2]); }
void store_vec(const glm::vec3& v, float* out) { out[0] = v.x; out[1] = v.y; out[2] = v.z; }

glm::quat normalized(const glm::quat& q) {
  const float n2 = q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w;
  if (!(n2 > 1e-30f) || !std::isfinite(n2)) return glm::quat(1, 0, 0, 0);
  const float inv = 1.0f / std::sqrt(n2);
  return glm::quat(q.w * inv, q.x * inv, q.y * inv, q.z * inv);
}

glm::quat rest(int joint) {
  switch (joint) {
    case kRHip: case kLHip: return glm::angleAxis(kPi, glm::vec3(0, 0, 1));
    case kRShoulder: return glm::angleAxis(kPi / 2, glm::vec3(0, 0, 1));
    case kLShoulder: return glm::angleAxis(-kPi / 2, glm::vec3(0, 0, 1));
    case kRAnkle: case kLAnkle: return glm::angleAxis(7 * kPi / 18, glm::vec3(1, 0, 0));
    case kRToeBase: case kLToeBase: return glm::angleAxis(kPi / 9, glm::vec3(1, 0, 0));
    default: return glm::quat(1, 0, 0, 0);
  }
}

static_assert(kBoneAxis[0] == 0 && kBoneAxis[1] == 1 && kBoneAxis[2] == 0, "fk() writes +Y bones");

void fk(const RigFrame& f, glm::quat world[kJointCount], glm::vec3 pos[kJointCount]) {
  const float* len = f.len ? f.len : kDefaultBoneLength;
  for (int j = 0; j < kJointCount; ++j) {
    const glm::quat q = normalized(load_quat(f.rot + 4 * j));
    world[j] = j == 0 ? q : world[kParents[j]] * rest(j) * q;
  }
  for (int j : kPositionOrder) {
    if (j == kPelvis) {
      pos[j] = load_vec(f.loc);
      continue;
    }
    const int o = offset_index(j);
    if (o >= 0) {
      pos[j] = pos[kOffsetBaseJoint[o]] +
               (f.off ? load_vec(f.off + 3 * o)
                      : world[kOffsetFrameJoint[o]] * load_vec(kDefaultOffset[o]));
      continue;
    }
    const int p = kParents[j];
    pos[j] = pos[p] + world[p] * glm::vec3(0, len[p], 0);  // along kBoneAxis
  }
}

void store_matrix(const glm::quat& rotation, const glm::vec3& position, float* out) {
  glm::mat4 m = glm::mat4_cast(rotation);
  m[3] = glm::vec4(position, 1.0f);
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) out[4 * c + r] = m[c][r];
}

glm::mat4 load_matrix(const float* in) {
  glm::mat4 m;
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) m[c][r] = in[4 * c + r];
  return m;
}

// The two frames around fractional frame t (clamped to [0, frames-1]) and the weight of the second.
struct Between {
  uint64_t f0 = 0, f1 = 0;
  float u = 0;
};

Between between(uint64_t frames, double t) {
  const double last = static_cast<double>(frames - 1);
  const double clamped = t < 0 ? 0 : (t > last ? last : t);
  Between at;
  at.f0 = static_cast<uint64_t>(clamped);
  at.f1 = at.f0 + 1 < frames ? at.f0 + 1 : at.f0;
  at.u = static_cast<float>(clamped - static_cast<double>(at.f0));
  return at;
}

void lerp(const float* a, const float* b, uint64_t n, float u, float* out) {
  for (uint64_t i = 0; i < n; ++i) out[i] = a[i] + u * (b[i] - a[i]);
}

}  // namespace

const int8_t kParents[kJointCount] = {-1, 0, 1, 2, 3, 0, 5, 6, 7, 0,
                                      9, 10, 11, 12, 13, 11, 15, 16, 11, 18};

const float kDefaultBoneLength[kJointCount] = {
    0.10f,                        // pelvis -> spine2
    0.44f, 0.43f, 0.16f, 0.07f,   // right thigh, shin, foot, toes
    0.44f, 0.43f, 0.16f, 0.07f,   // left
    0.12f, 0.12f, 0.16f,          // spine2, spine3, spine4 (-> baseNeck)
    0.29f, 0.26f, 0.18f,          // right upper arm, forearm, hand
    0.29f, 0.26f, 0.18f,          // left
    0.10f, 0.22f};                // neck, head

const float kDefaultOffset[kOffsetCount][3] = {
    {-0.09f, -0.08f, 0.0f}, {0.09f, -0.08f, 0.0f},    // hips below and beside the pelvis
    {-0.17f, -0.05f, 0.0f}, {0.17f, -0.05f, 0.0f}};   // shoulders beside the base of the neck

const char* joint_name(int joint) noexcept {
  static const char* const kNames[kJointCount] = {
      "pelvis", "rHip", "rKnee", "rAnkle", "rToeBase", "lHip", "lKnee", "lAnkle", "lToeBase",
      "spine2", "spine3", "spine4", "rShoulder", "rElbow", "rWrist", "lShoulder", "lElbow",
      "lWrist", "baseNeck", "baseHead"};
  return joint >= 0 && joint < kJointCount ? kNames[joint] : "";
}

void rest_rotation(int joint, float out_xyzw[4]) noexcept { store_quat(rest(joint), out_xyzw); }

int offset_index(int joint) noexcept {
  for (int o = 0; o < kOffsetCount; ++o)
    if (kOffsetJoint[o] == joint) return o;
  return -1;
}

void normalize_quat(const float in[4], float out[4]) noexcept {
  store_quat(normalized(load_quat(in)), out);
}

void slerp(const float a[4], const float b[4], float t, float out[4]) noexcept {
  const glm::quat qa = normalized(load_quat(a));
  glm::quat qb = normalized(load_quat(b));
  float d = glm::dot(qa, qb);
  if (d < 0) {  // double cover: -q is the same rotation, the other way round
    qb = -qb;
    d = -d;
  }
  glm::quat r;
  if (d > 0.9995f) {
    r = qa + t * (qb - qa);
  } else {
    const float theta = std::acos(d);
    const float s = std::sin(theta);
    r = (std::sin((1 - t) * theta) / s) * qa + (std::sin(t * theta) / s) * qb;
  }
  store_quat(normalized(r), out);
}

bool forward_kinematics(const RigFrame& frame, float positions[kJointCount * 3],
                        float world_rotations[kJointCount * 4]) noexcept {
  if (!frame.loc || !frame.rot || !positions) return false;
  glm::quat world[kJointCount];
  glm::vec3 pos[kJointCount];
  fk(frame, world, pos);
  for (int j = 0; j < kJointCount; ++j) {
    store_vec(pos[j], positions + 3 * j);
    if (world_rotations) store_quat(world[j], world_rotations + 4 * j);
  }
  return true;
}

bool forward_kinematics_batch(size_t count, const float* loc, const float* rot, const float* off,
                              const float* len, float* positions, float* world_rotations) noexcept {
  if (count == 0) return true;
  if (!loc || !rot || !positions) return false;
  for (size_t r = 0; r < count; ++r) {
    RigFrame f;
    f.loc = loc + 3 * r;
    f.rot = rot + 4 * kJointCount * r;
    f.off = off ? off + 3 * kOffsetCount * r : nullptr;
    f.len = len ? len + kJointCount * r : nullptr;
    forward_kinematics(f, positions + 3 * kJointCount * r,
                       world_rotations ? world_rotations + 4 * kJointCount * r : nullptr);
  }
  return true;
}

void local_from_world(const float world[kJointCount * 4], float local[kJointCount * 4]) noexcept {
  glm::quat w[kJointCount];
  for (int j = 0; j < kJointCount; ++j) w[j] = normalized(load_quat(world + 4 * j));
  for (int j = 0; j < kJointCount; ++j) {
    const glm::quat q = j == 0 ? w[0] : glm::inverse(rest(j)) * glm::inverse(w[kParents[j]]) * w[j];
    store_quat(normalized(q), local + 4 * j);
  }
}

bool sample(const RigTrack& track, double t, float* out_loc, float* out_rot, float* out_off) noexcept {
  if (track.frames == 0 || !track.loc || std::isnan(t)) return false;
  if ((track.numRot > 0 && !track.rot) || (track.numOff > 0 && !track.off)) return false;
  const Between at = between(track.frames, t);
  if (out_loc) lerp(track.loc + 3 * at.f0, track.loc + 3 * at.f1, 3, at.u, out_loc);
  const uint32_t offsets = track.numOff < track.offSampled ? track.numOff : track.offSampled;
  if (out_off && offsets > 0) {
    const uint64_t stride = 3ull * track.numOff;
    lerp(track.off + stride * at.f0, track.off + stride * at.f1, 3ull * offsets, at.u, out_off);
  }
  if (out_rot) {
    const uint64_t stride = 4ull * track.numRot;
    for (uint32_t j = 0; j < track.numRot; ++j)
      slerp(track.rot + stride * at.f0 + 4 * j, track.rot + stride * at.f1 + 4 * j, at.u,
            out_rot + 4 * j);
  }
  return true;
}

void bind_matrices(const float* len, float out[kJointCount * kMatrixFloats]) noexcept {
  const float zero[3] = {0, 0, 0};
  float identity[kJointCount * 4];
  for (int j = 0; j < kJointCount; ++j) store_quat(glm::quat(1, 0, 0, 0), identity + 4 * j);
  RigFrame f;
  f.loc = zero;
  f.rot = identity;
  f.len = len;
  glm::quat world[kJointCount];
  glm::vec3 pos[kJointCount];
  fk(f, world, pos);
  for (int j = 0; j < kJointCount; ++j) store_matrix(world[j], pos[j], out + kMatrixFloats * j);
}

void inverse_bind_matrices(const float* len, float out[kJointCount * kMatrixFloats]) noexcept {
  bind_matrices(len, out);
  for (int j = 0; j < kJointCount; ++j) {
    float* m = out + kMatrixFloats * j;
    // Rigid transform [R|t]: inverse is [R^T | -R^T t], exact without a general inverse.
    const glm::mat4 b = load_matrix(m);
    const glm::mat3 rt = glm::transpose(glm::mat3(b));
    glm::mat4 inv(rt);
    inv[3] = glm::vec4(-(rt * glm::vec3(b[3])), 1.0f);
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 4; ++r) m[4 * c + r] = inv[c][r];
  }
}

void skinning_matrices(const RigFrame* rigs, size_t count, const float* inverse_bind,
                       float* out) noexcept {
  if (!rigs || !inverse_bind || !out) return;
  for (size_t r = 0; r < count; ++r) {
    float* rig_out = out + r * kJointCount * kMatrixFloats;
    if (!rigs[r].loc || !rigs[r].rot) {
      for (int j = 0; j < kJointCount; ++j)
        store_matrix(glm::quat(1, 0, 0, 0), glm::vec3(0), rig_out + kMatrixFloats * j);
      continue;
    }
    glm::quat world[kJointCount];
    glm::vec3 pos[kJointCount];
    fk(rigs[r], world, pos);
    for (int j = 0; j < kJointCount; ++j) {
      glm::mat4 m = glm::mat4_cast(world[j]);
      m[3] = glm::vec4(pos[j], 1.0f);
      const glm::mat4 skin = m * load_matrix(inverse_bind + kMatrixFloats * j);
      for (int c = 0; c < 4; ++c)
        for (int rr = 0; rr < 4; ++rr) rig_out[kMatrixFloats * j + 4 * c + rr] = skin[c][rr];
    }
  }
}

}  // namespace pose
}  // namespace rigstream
