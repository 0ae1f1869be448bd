// Pose maths (rigstream/pose.h): skeleton constants, quaternion helpers, sampling, FK, skinning.
// Expected values come from the formulas of docs/skeleton.md worked by hand, not from the code
// under test.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <iterator>
#include <vector>

#include "rigstream/pose.h"

namespace pose = rigstream::pose;

namespace {

constexpr float kPi = 3.14159265358979323846f;

std::vector<float> identity_rotations() {
  std::vector<float> q(pose::kJointCount * 4, 0.0f);
  for (int j = 0; j < pose::kJointCount; ++j) q[4 * j + 3] = 1.0f;
  return q;
}

void axis_angle(float x, float y, float z, float angle, float* out) {
  const float s = std::sin(angle / 2);
  out[0] = x * s; out[1] = y * s; out[2] = z * s; out[3] = std::cos(angle / 2);
}

void require_vec(const float* got, float x, float y, float z, float eps = 1e-5f) {
  CHECK(got[0] == Approx(x).margin(eps));
  CHECK(got[1] == Approx(y).margin(eps));
  CHECK(got[2] == Approx(z).margin(eps));
}

std::vector<float> fk_positions(const float* loc, const float* rot, const float* off = nullptr,
                                const float* len = nullptr) {
  std::vector<float> p(pose::kJointCount * 3);
  pose::RigFrame f;
  f.loc = loc; f.rot = rot; f.off = off; f.len = len;
  REQUIRE(pose::forward_kinematics(f, p.data(), nullptr));
  return p;
}

}  // namespace

TEST_CASE("skeleton constants follow docs/skeleton.md", "[pose]") {
  const int8_t parents[20] = {-1, 0, 1, 2, 3, 0, 5, 6, 7, 0, 9, 10, 11, 12, 13, 11, 15, 16, 11, 18};
  for (int j = 0; j < 20; ++j) CHECK(pose::kParents[j] == parents[j]);
  CHECK(std::string(pose::joint_name(0)) == "pelvis");
  CHECK(std::string(pose::joint_name(19)) == "baseHead");
  CHECK(std::string(pose::joint_name(20)).empty());
  float r[4];
  pose::rest_rotation(pose::kRShoulder, r);  // rotZ(+pi/2)
  require_vec(r, 0, 0, std::sin(kPi / 4));
  CHECK(r[3] == Approx(std::cos(kPi / 4)));
  pose::rest_rotation(pose::kLAnkle, r);  // rotX(7pi/18)
  require_vec(r, std::sin(7 * kPi / 36), 0, 0);
}

TEST_CASE("T-pose: legs down, arms out, feet forward", "[pose]") {
  const float loc[3] = {1, 2, 3};
  const auto q = identity_rotations();
  const auto p = fk_positions(loc, q.data());
  const float* len = pose::kDefaultBoneLength;
  const float* rhip_off = pose::kDefaultOffset[0];
  // right hip = pelvis + default offset (W_0 = identity); knee straight below it
  require_vec(&p[3 * 1], 1 + rhip_off[0], 2 + rhip_off[1], 3 + rhip_off[2]);
  require_vec(&p[3 * 2], 1 + rhip_off[0], 2 + rhip_off[1] - len[1], 3);
  require_vec(&p[3 * 3], 1 + rhip_off[0], 2 + rhip_off[1] - len[1] - len[2], 3);
  // ankle bone: leg frame rotZ(pi) then rotX(70deg): down by cos 70, forward (+Z) by sin 70
  const float a = 7 * kPi / 18;
  require_vec(&p[3 * 4], 1 + rhip_off[0], 2 + rhip_off[1] - len[1] - len[2] - len[3] * std::cos(a),
              3 + len[3] * std::sin(a));
  // spine straight up; right arm to -X, left arm to +X from the shoulders
  const float neck_y = 2 + len[0] + len[9] + len[10] + len[11];
  require_vec(&p[3 * 18], 1, neck_y, 3);
  require_vec(&p[3 * 19], 1, neck_y + len[18], 3);
  const float* rsh = pose::kDefaultOffset[2];
  require_vec(&p[3 * 12], 1 + rsh[0], neck_y + rsh[1], 3 + rsh[2]);
  require_vec(&p[3 * 13], 1 + rsh[0] - len[12], neck_y + rsh[1], 3);
  require_vec(&p[3 * 17], 1 + pose::kDefaultOffset[3][0] + len[15] + len[16],
              neck_y + pose::kDefaultOffset[3][1], 3);
}

TEST_CASE("FK: pelvis rotation turns the body, offsets and lengths are used as given", "[pose]") {
  const float loc[3] = {0, 1, 0};
  auto q = identity_rotations();
  axis_angle(0, 1, 0, kPi / 2, &q[0]);  // turn left: facing +Z becomes facing +X
  float off[12] = {-0.1f, -0.1f, 0, 0.1f, -0.1f, 0, -0.2f, 0, 0, 0.2f, 0, 0};
  std::vector<float> len(pose::kDefaultBoneLength, pose::kDefaultBoneLength + 20);
  len[1] = 0.5f;
  const auto p = fk_positions(loc, q.data(), off, len.data());
  // world-space offsets are not rotated by the pelvis
  require_vec(&p[3 * 1], -0.1f, 0.9f, 0);
  require_vec(&p[3 * 2], -0.1f, 0.4f, 0);
  // spine goes up regardless of yaw; right shoulder = neck + given offset
  const float neck_y = 1 + len[0] + len[9] + len[10] + len[11];
  require_vec(&p[3 * 12], -0.2f, neck_y, 0);
  // the feet follow the yaw: ankle bone forward is now +X
  const float a = 7 * kPi / 18;
  CHECK(p[3 * 4] - p[3 * 3] == Approx(len[3] * std::sin(a)).margin(1e-5));
  // the leg frame is rotZ(pi) (local X = world -X), so a knee bent by -90deg about its local X
  // axis moves the shin backwards (-Z): knees bend the right way with negative angles
  auto bent = identity_rotations();
  axis_angle(1, 0, 0, -kPi / 2, &bent[4 * pose::kRKnee]);
  const float origin[3] = {0, 0, 0};
  const auto pb = fk_positions(origin, bent.data());
  CHECK(pb[3 * 3 + 2] < pb[3 * 2 + 2] - 0.4f);
}

TEST_CASE("FK normalises decoded quaternions and survives zero / NaN ones", "[pose]") {
  const float loc[3] = {0, 0, 0};
  auto q = identity_rotations();
  auto scaled = q;
  for (float& v : scaled) v *= 3.0f;
  CHECK(fk_positions(loc, q.data()) == fk_positions(loc, scaled.data()));
  auto bad = q;
  bad[4 * 2 + 3] = 0;                  // zero quaternion
  bad[4 * 6 + 0] = std::nanf("");      // NaN quaternion
  const auto p = fk_positions(loc, bad.data());
  for (float v : p) CHECK(std::isfinite(v));
  CHECK(p == fk_positions(loc, q.data()));
  float out[4];
  const float zero[4] = {0, 0, 0, 0};
  pose::normalize_quat(zero, out);
  require_vec(out, 0, 0, 0);
  CHECK(out[3] == 1.0f);
  pose::RigFrame missing;
  float pos[60];
  CHECK_FALSE(pose::forward_kinematics(missing, pos, nullptr));
}

TEST_CASE("slerp takes the short arc and interpolates the angle", "[pose]") {
  float a[4], b[4], out[4];
  axis_angle(0, 0, 1, 0.2f, a);
  axis_angle(0, 0, 1, 1.0f, b);
  pose::slerp(a, b, 0.5f, out);
  CHECK(2 * std::atan2(out[2], out[3]) == Approx(0.6f).margin(1e-5));
  // -b is the same rotation: the result must be the same rotation, not the long way round
  float nb[4] = {-b[0], -b[1], -b[2], -b[3]};
  float out2[4];
  pose::slerp(a, nb, 0.5f, out2);
  const float dot = out[0] * out2[0] + out[1] * out2[1] + out[2] * out2[2] + out[3] * out2[3];
  CHECK(std::fabs(dot) == Approx(1.0f).margin(1e-6));
  pose::slerp(a, b, 0.0f, out);
  CHECK(out[2] == Approx(a[2]).margin(1e-6));
  pose::slerp(a, a, 0.3f, out);  // nearly-equal branch
  CHECK(out[2] == Approx(a[2]).margin(1e-6));
}

TEST_CASE("sample interpolates between frames and clamps outside", "[pose]") {
  // two frames of a 1-rotation track
  const float loc[6] = {0, 0, 0, 2, 4, 6};
  float rot[8];
  axis_angle(0, 1, 0, 0, rot);
  axis_angle(0, 1, 0, 1.2f, rot + 4);
  const float off[6] = {1, 1, 1, 3, 3, 3};
  pose::RigTrack t;
  t.frames = 2; t.numRot = 1; t.numOff = 1; t.loc = loc; t.rot = rot; t.off = off;
  float l[3], r[4], o[3];
  REQUIRE(pose::sample(t, 0.25, l, r, o));
  require_vec(l, 0.5f, 1, 1.5f);
  require_vec(o, 1.5f, 1.5f, 1.5f);
  CHECK(2 * std::atan2(r[1], r[3]) == Approx(0.3f).margin(1e-5));
  REQUIRE(pose::sample(t, 7.0, l, r, o));
  require_vec(l, 2, 4, 6);
  REQUIRE(pose::sample(t, -3.0, l, nullptr, nullptr));
  require_vec(l, 0, 0, 0);
  CHECK_FALSE(pose::sample(t, std::nan(""), l, r, o));
  pose::RigTrack empty;
  CHECK_FALSE(pose::sample(empty, 0, l, r, o));
  t.rot = nullptr;
  CHECK_FALSE(pose::sample(t, 0, l, r, o));
}

TEST_CASE("sample writes only the first offSampled offsets of each frame", "[pose]") {
  // two frames of 6 offsets each; offset i of frame f is (10f + i) in every component
  float off[2 * 6 * 3];
  for (int f = 0; f < 2; ++f)
    for (int i = 0; i < 6; ++i)
      for (int c = 0; c < 3; ++c) off[18 * f + 3 * i + c] = static_cast<float>(10 * f + i);
  const float loc[6] = {0, 0, 0, 0, 0, 0};
  pose::RigTrack t;
  t.frames = 2; t.numOff = 6; t.loc = loc; t.off = off;
  t.offSampled = pose::kOffsetCount;
  float o[6 * 3];
  std::fill(std::begin(o), std::end(o), -1.0f);
  REQUIRE(pose::sample(t, 0.5, nullptr, nullptr, o));
  for (int i = 0; i < pose::kOffsetCount; ++i) require_vec(o + 3 * i, 5.0f + i, 5.0f + i, 5.0f + i);
  for (int i = 3 * pose::kOffsetCount; i < 18; ++i) CHECK(o[i] == -1.0f);  // the rest untouched
  t.offSampled = 100;  // more than numOff: all of them
  REQUIRE(pose::sample(t, 1.0, nullptr, nullptr, o));
  require_vec(o + 15, 15, 15, 15);
}

TEST_CASE("offset joints and the FK order", "[pose]") {
  for (int o = 0; o < pose::kOffsetCount; ++o)
    CHECK(pose::offset_index(pose::kOffsetJoint[o]) == o);
  CHECK(pose::offset_index(pose::kRHip) == 0);
  CHECK(pose::offset_index(pose::kLShoulder) == 3);
  CHECK(pose::offset_index(pose::kRKnee) == -1);
  CHECK(pose::offset_index(-1) == -1);
  // every joint comes after its parent, and baseNeck before the shoulders it carries
  int seen[pose::kJointCount] = {};
  for (int k = 0; k < pose::kJointCount; ++k) {
    const int j = pose::kPositionOrder[k];
    const int o = pose::offset_index(j);
    if (j != pose::kPelvis) CHECK(seen[o >= 0 ? pose::kOffsetBaseJoint[o] : pose::kParents[j]]);
    seen[j] = 1;
  }
}

TEST_CASE("local_from_world inverts FK's rotation chain", "[pose]") {
  auto q = identity_rotations();
  for (int j = 0; j < 20; ++j) axis_angle(0.6f, 0.0f, 0.8f, 0.1f * static_cast<float>(j + 1), &q[4 * j]);
  const float loc[3] = {0, 0, 0};
  std::vector<float> pos(60), world(80), local(80);
  pose::RigFrame f;
  f.loc = loc; f.rot = q.data();
  REQUIRE(pose::forward_kinematics(f, pos.data(), world.data()));
  pose::local_from_world(world.data(), local.data());
  for (int j = 0; j < 20; ++j) {
    float d = 0;
    for (int c = 0; c < 4; ++c) d += local[4 * j + c] * q[4 * j + c];
    CHECK(std::fabs(d) == Approx(1.0f).margin(1e-5));
  }
}

TEST_CASE("skinning matrices: identity in the bind pose, rigid otherwise", "[pose]") {
  std::vector<float> inv(20 * 16), bind(20 * 16);
  pose::inverse_bind_matrices(nullptr, inv.data());
  pose::bind_matrices(nullptr, bind.data());
  const float origin[3] = {0, 0, 0};
  auto q = identity_rotations();
  pose::RigFrame rigs[2];
  rigs[0].loc = origin; rigs[0].rot = q.data();
  const float moved[3] = {5, 0, -2};
  auto turned = identity_rotations();
  axis_angle(0, 1, 0, kPi, &turned[0]);
  rigs[1].loc = moved; rigs[1].rot = turned.data();
  std::vector<float> skin(2 * 20 * 16);
  pose::skinning_matrices(rigs, 2, inv.data(), skin.data());
  for (int j = 0; j < 20; ++j)
    for (int k = 0; k < 16; ++k)
      CHECK(skin[16 * j + k] == Approx((k % 5 == 0) ? 1.0f : 0.0f).margin(1e-5));
  // rig 1 turned half round about +Y at (5,0,-2): the bind position of the left wrist maps to
  // the posed wrist from FK
  const float* m = &skin[20 * 16 + 16 * pose::kLWrist];
  const float* b = &bind[16 * pose::kLWrist + 12];  // bind translation column
  const float x = m[0] * b[0] + m[4] * b[1] + m[8] * b[2] + m[12];
  const float y = m[1] * b[0] + m[5] * b[1] + m[9] * b[2] + m[13];
  const float z = m[2] * b[0] + m[6] * b[1] + m[10] * b[2] + m[14];
  const auto p = fk_positions(moved, turned.data());
  require_vec(&p[3 * pose::kLWrist], x, y, z, 1e-4f);
  CHECK(p[3 * pose::kLWrist] < 5.0f);  // left arm now points to -X
}

TEST_CASE("batch FK equals per-rig FK", "[pose]") {
  auto q = identity_rotations();
  std::vector<float> rot2(q);
  rot2.insert(rot2.end(), q.begin(), q.end());
  axis_angle(1, 0, 0, 0.5f, &rot2[80 + 4 * 13]);
  const float loc[6] = {0, 1, 0, 3, 1, 0};
  std::vector<float> pos(120);
  REQUIRE(pose::forward_kinematics_batch(2, loc, rot2.data(), nullptr, nullptr, pos.data(), nullptr));
  const auto p1 = fk_positions(loc + 3, rot2.data() + 80);
  for (int i = 0; i < 60; ++i) CHECK(pos[60 + i] == p1[i]);
  CHECK_FALSE(pose::forward_kinematics_batch(1, nullptr, rot2.data(), nullptr, nullptr, pos.data(), nullptr));
}
