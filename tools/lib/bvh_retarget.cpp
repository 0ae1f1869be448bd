// BVH skeleton -> the 20-joint rig: joint mapping, unit detection, retargeting, error measure.
#include <cctype>
#include <cmath>
#include <cstring>
#include <sstream>
#include <strings.h>

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>

#include "bvh.h"
#include "rigstream/pose.h"

namespace rigstream {
namespace tools {
namespace bvh {
namespace {

namespace P = rigstream::pose;

// The rig joint (or tip) each slot's bone points at: the bone that starts at slot i ends there.
constexpr int kBoneChild[P::kJointCount] = {9, 2, 3, 4, kTipRToe, 6, 7, 8, kTipLToe, 10, 11, 18,
                                            13, 14, kTipRHand, 16, 17, kTipLHand, 19, kTipHead};

// Candidate BVH names per slot, first match wins (a node already taken by another slot is
// skipped, which is how "Spine" becomes spine2 in Mixamo files but spine3 in CMU ones).
const std::vector<std::vector<const char*>>& name_table() {
  static const std::vector<std::vector<const char*>> kTable = {
      {"Hips", "hip", "CC_Base_Hip", "pelvis"},
      {"RightUpLeg", "rThigh", "CC_Base_R_Thigh", "RightHip", "RightThigh", "R_Thigh"},
      {"RightLeg", "rShin", "CC_Base_R_Calf", "RightKnee", "RightShin", "R_Calf"},
      {"RightFoot", "rFoot", "CC_Base_R_Foot", "RightAnkle", "R_Foot"},
      {"RightToeBase", "CC_Base_R_ToeBase", "RightToe", "rToe", "RightToes"},
      {"LeftUpLeg", "lThigh", "CC_Base_L_Thigh", "LeftHip", "LeftThigh", "L_Thigh"},
      {"LeftLeg", "lShin", "CC_Base_L_Calf", "LeftKnee", "LeftShin", "L_Calf"},
      {"LeftFoot", "lFoot", "CC_Base_L_Foot", "LeftAnkle", "L_Foot"},
      {"LeftToeBase", "CC_Base_L_ToeBase", "LeftToe", "lToe", "LeftToes"},
      {"LowerBack", "abdomen", "CC_Base_Waist", "Spine"},
      {"Spine", "chest", "CC_Base_Spine01", "Spine1"},
      {"Spine1", "Chest2", "CC_Base_Spine02", "Spine2"},
      {"RightArm", "rShldr", "CC_Base_R_Upperarm", "RightUpArm", "RightShoulder"},
      {"RightForeArm", "rForeArm", "CC_Base_R_Forearm", "RightElbow", "RightLowArm"},
      {"RightHand", "rHand", "CC_Base_R_Hand", "RightWrist"},
      {"LeftArm", "lShldr", "CC_Base_L_Upperarm", "LeftUpArm", "LeftShoulder"},
      {"LeftForeArm", "lForeArm", "CC_Base_L_Forearm", "LeftElbow", "LeftLowArm"},
      {"LeftHand", "lHand", "CC_Base_L_Hand", "LeftWrist"},
      {"Neck1", "Neck", "CC_Base_NeckTwist01"},
      {"Head", "CC_Base_Head"},
      {"RightToe_End", "CC_Base_R_MidToe1"},
      {"LeftToe_End", "CC_Base_L_MidToe1"},
      {"RightHandIndex1", "rMid1", "CC_Base_R_Mid1", "RFingers", "RightHandMiddle1"},
      {"LeftHandIndex1", "lMid1", "CC_Base_L_Mid1", "LFingers", "LeftHandMiddle1"},
      {"HeadTop_End", "Head_End"}};
  return kTable;
}

// Rig parent of a slot (tips: the joint whose bone ends at them).
int slot_parent(int slot) {
  if (slot < P::kJointCount) return P::kParents[slot];
  for (int j = 0; j < P::kJointCount; ++j)
    if (kBoneChild[j] == slot) return j;
  return -1;
}

bool optional_slot(int slot) {
  return slot == P::kSpine2 || slot == P::kSpine3 || slot == P::kSpine4 || slot == P::kBaseNeck ||
         slot == P::kRToeBase || slot == P::kLToeBase || slot >= P::kJointCount;
}

std::string strip_prefix(const std::string& name) {
  const size_t colon = name.rfind(':');
  return colon == std::string::npos ? name : name.substr(colon + 1);
}

int find_node(const Clip& clip, const std::string& wanted, const std::vector<bool>& used) {
  for (size_t i = 0; i < clip.nodes.size(); ++i) {
    if (used[i] || clip.nodes[i].end_site) continue;
    if (strcasecmp(strip_prefix(clip.nodes[i].name).c_str(), wanted.c_str()) == 0 ||
        strcasecmp(clip.nodes[i].name.c_str(), wanted.c_str()) == 0)
      return static_cast<int>(i);
  }
  return -1;
}

int end_site_child(const Clip& clip, int node) {
  if (node < 0) return -1;
  for (size_t i = 0; i < clip.nodes.size(); ++i)
    if (clip.nodes[i].parent == node && clip.nodes[i].end_site) return static_cast<int>(i);
  return -1;
}

bool descends_from(const Clip& clip, int node, int ancestor) {
  for (int n = clip.nodes[node].parent; n >= 0; n = clip.nodes[n].parent)
    if (n == ancestor) return true;
  return false;
}

int slot_by_name(const std::string& name) {
  for (int s = 0; s < kSlotCount; ++s)
    if (strcasecmp(slot_name(s), name.c_str()) == 0) return s;
  char* end = nullptr;
  const long v = std::strtol(name.c_str(), &end, 10);
  if (!name.empty() && *end == '\0' && v >= 0 && v < kSlotCount) return static_cast<int>(v);
  return -1;
}

// Applies "slot = name" lines. forced[s]: the file decided slot s (mapped or "-").
Error apply_mapping_text(const Clip& clip, const std::string& text, Mapping& out, bool forced[],
                         std::vector<bool>& used) {
  std::istringstream in(text);
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    const size_t hash = line.find('#');
    if (hash != std::string::npos) line.resize(hash);
    for (char& c : line)
      if (c == '=' || c == '\t' || c == '\r') c = ' ';
    std::istringstream fields(line);
    std::string slot_text, node_text, extra;
    if (!(fields >> slot_text)) continue;
    if (!(fields >> node_text) || (fields >> extra))
      return Error{ErrorCode::mapping, number, "mapping lines are 'rigJoint = bvhJoint'"};
    const int slot = slot_by_name(slot_text);
    if (slot < 0) return Error{ErrorCode::mapping, number, "unknown rig joint '" + slot_text + "'"};
    forced[slot] = true;
    if (node_text == "-") continue;
    std::vector<bool> none(clip.nodes.size(), false);
    int node = find_node(clip, node_text, none);
    if (node < 0) {  // End Sites by their "<joint>/End" name
      for (size_t i = 0; i < clip.nodes.size(); ++i)
        if (strcasecmp(clip.nodes[i].name.c_str(), node_text.c_str()) == 0) node = static_cast<int>(i);
    }
    if (node < 0) return Error{ErrorCode::mapping, number, "no BVH joint named '" + node_text + "'"};
    out.node[slot] = node;
    used[node] = true;
  }
  return Error{};
}

// ---- retargeting maths ----

using glm::dquat;
using glm::dvec3;

dvec3 unit_or_zero(const dvec3& v) {
  const double n = glm::length(v);
  return n > 1e-12 ? v / n : dvec3(0.0);
}

// Shortest rotation taking unit u onto unit v.
dquat swing(const dvec3& u, const dvec3& v) {
  const double d = glm::dot(u, v);
  if (d < -0.999999) {
    dvec3 axis = glm::cross(u, dvec3(1, 0, 0));
    if (glm::length(axis) < 1e-6) axis = glm::cross(u, dvec3(0, 1, 0));
    return glm::angleAxis(glm::pi<double>(), glm::normalize(axis));
  }
  const dvec3 c = glm::cross(u, v);
  return glm::normalize(dquat(1 + d, c.x, c.y, c.z));
}

// A frame with +Y along `y` and +X as close to `hint` as orthogonality allows; weight = how well
// the hint determines the roll (0: not at all).
dquat frame_from(const dvec3& y, const dvec3& hint, double& weight) {
  const dvec3 x_raw = hint - glm::dot(hint, y) * y;
  weight = glm::length(x_raw);
  if (weight < 1e-3) return dquat(1, 0, 0, 0);
  const dvec3 x = x_raw / weight;
  const dvec3 z = glm::cross(x, y);
  return glm::normalize(glm::quat_cast(glm::dmat3(x, y, z)));
}

struct FrameTargets {
  dvec3 t[kSlotCount];
  bool has[kSlotCount] = {};
  dquat orient[P::kJointCount];  // BVH world rotation driving each joint's roll
};

class Retargeter {
 public:
  Retargeter(const Clip& clip, const Mapping& mapping, double scale)
      : clip_(clip), mapping_(mapping), scale_(scale) {
    plan();
  }

  void targets(uint64_t frame, FrameTargets& out) {
    forward_kinematics(clip_, frame, pos_, rot_);
    for (int s = 0; s < kSlotCount; ++s) {
      const int n = mapping_.node[s];
      out.has[s] = n >= 0;
      if (n >= 0) out.t[s] = scale_ * dvec3(pos_[3 * n], pos_[3 * n + 1], pos_[3 * n + 2]);
    }
    for (const Between& b : between_) {
      if (!out.has[b.from] || !out.has[b.to]) continue;
      out.t[b.slot] = glm::mix(out.t[b.from], out.t[b.to], b.fraction);
      out.has[b.slot] = true;
    }
    for (int j = 0; j < P::kJointCount; ++j) {
      const int n = orient_node_[j];
      out.orient[j] = n < 0 ? dquat(1, 0, 0, 0)
                            : glm::normalize(dquat(rot_[4 * n + 3], rot_[4 * n], rot_[4 * n + 1], rot_[4 * n + 2]));
    }
  }

  // Geometric frame of joint j (Y along its bone, X by anatomy) for roll calibration.
  static bool geometric_frame(const FrameTargets& f, int j, dquat& out, double& weight) {
    auto dir = [&f](int a, int b) {
      return f.has[a] && f.has[b] ? unit_or_zero(f.t[b] - f.t[a]) : dvec3(0.0);
    };
    const int child = kBoneChild[j];
    dvec3 y = dir(j, child);
    if (j == P::kPelvis && glm::length(y) == 0) y = dir(P::kPelvis, P::kSpine3);
    if (glm::length(y) == 0) return false;
    const dvec3 body_up = dir(P::kPelvis, P::kBaseNeck);
    dvec3 hint;
    switch (j) {
      case P::kPelvis: case P::kSpine2: case P::kSpine3:
        hint = f.t[P::kLHip] - f.t[P::kRHip];
        break;
      case P::kSpine4: case P::kBaseNeck: case P::kBaseHead:
        hint = f.t[P::kLShoulder] - f.t[P::kRShoulder];
        break;
      case P::kRHip: case P::kRKnee: case P::kLHip: case P::kLKnee: {
        const int hip = j <= P::kRToeBase ? P::kRHip : P::kLHip;
        const dvec3 a = dir(hip, hip + 1), b = dir(hip + 1, hip + 2), c = dir(hip + 2, hip + 3);
        hint = -glm::cross(a, b) + 0.2 * glm::cross(b, c);  // knee hinge, else the foot
        break;
      }
      case P::kRAnkle: case P::kRToeBase: case P::kLAnkle: case P::kLToeBase: {
        const int hip = j <= P::kRToeBase ? P::kRHip : P::kLHip;
        hint = glm::cross(dir(hip + 1, hip + 2), dir(hip + 2, hip + 3));
        break;
      }
      default: {  // arms: elbow hinge, else up for the right arm and down for the left
        const int shoulder = j <= P::kRWrist ? P::kRShoulder : P::kLShoulder;
        const double side = shoulder == P::kRShoulder ? 1.0 : -1.0;
        hint = glm::cross(dir(shoulder, shoulder + 1), dir(shoulder + 1, shoulder + 2)) + 0.2 * side * body_up;
        break;
      }
    }
    out = frame_from(y, hint, weight);
    return weight > 0;
  }

  int orient_node(int j) const { return orient_node_[j]; }
  bool measured(int j) const { return mapping_.node[j] >= 0; }

 private:
  struct Between { int slot, from, to; double fraction; };

  // Unmapped spine joints lie evenly between their nearest mapped neighbours on the chain;
  // roll comes from the nearest mapped joint above.
  void plan() {
    const int chain[] = {P::kPelvis, P::kSpine2, P::kSpine3, P::kSpine4, P::kBaseNeck, P::kBaseHead};
    for (int k = 1; k < 5; ++k) {
      if (mapping_.node[chain[k]] >= 0) continue;
      int a = k - 1, b = k + 1;
      while (mapping_.node[chain[a]] < 0) --a;
      while (mapping_.node[chain[b]] < 0) ++b;
      between_.push_back({chain[k], chain[a], chain[b], double(k - a) / double(b - a)});
    }
    for (int j = 0; j < P::kJointCount; ++j) {
      int s = j;
      while (s >= 0 && mapping_.node[s] < 0) s = P::kParents[s];
      int n = s >= 0 ? mapping_.node[s] : -1;
      if (n >= 0 && clip_.nodes[n].end_site) n = clip_.nodes[n].parent;  // End Sites carry no rotation
      orient_node_[j] = n;
    }
  }

  const Clip& clip_;
  const Mapping& mapping_;
  double scale_;
  std::vector<Between> between_;
  int orient_node_[P::kJointCount];
  std::vector<double> pos_, rot_;
};

void store(const dquat& q, float* out) {
  out[0] = static_cast<float>(q.x); out[1] = static_cast<float>(q.y);
  out[2] = static_cast<float>(q.z); out[3] = static_cast<float>(q.w);
}

}  // namespace

const char* slot_name(int slot) {
  static const char* const kNames[kSlotCount] = {
      "pelvis", "rHip", "rKnee", "rAnkle", "rToeBase", "lHip", "lKnee", "lAnkle", "lToeBase",
      "spine2", "spine3", "spine4", "rShoulder", "rElbow", "rWrist", "lShoulder", "lElbow",
      "lWrist", "baseNeck", "baseHead", "rToeTip", "lToeTip", "rHandTip", "lHandTip", "headTip"};
  return slot >= 0 && slot < kSlotCount ? kNames[slot] : "";
}

Error resolve_mapping(const Clip& clip, const std::string& mapping_text, Mapping& out) {
  out = Mapping{};
  if (clip.nodes.empty()) return Error{ErrorCode::mapping, 0, "the clip has no joints"};
  bool forced[kSlotCount] = {};
  std::vector<bool> used(clip.nodes.size(), false);
  Error e = apply_mapping_text(clip, mapping_text, out, forced, used);
  if (!e.ok()) return e;
  const auto& table = name_table();
  for (int s = 0; s < kSlotCount; ++s) {
    if (forced[s]) continue;
    for (const char* name : table[s]) {
      const int n = find_node(clip, name, used);
      if (n >= 0) { out.node[s] = n; used[n] = true; break; }
    }
  }
  if (!forced[P::kPelvis] && out.node[P::kPelvis] < 0) out.node[P::kPelvis] = 0;
  // toes without a toe joint: the foot's End Site; bone tips: the End Site of the last joint
  for (int toe : {P::kRToeBase, P::kLToeBase})
    if (!forced[toe] && out.node[toe] < 0) out.node[toe] = end_site_child(clip, out.node[toe - 1]);
  for (int tip = P::kJointCount; tip < kSlotCount; ++tip) {
    const int owner = slot_parent(tip);
    if (!forced[tip] && out.node[tip] < 0 && out.node[owner] >= 0 && !clip.nodes[out.node[owner]].end_site)
      out.node[tip] = end_site_child(clip, out.node[owner]);
  }
  for (int s = 0; s < kSlotCount; ++s) {
    if (out.node[s] < 0) {
      if (optional_slot(s)) continue;
      std::string tried;
      for (const char* name : table[s]) tried += std::string(tried.empty() ? "" : ", ") + name;
      return Error{ErrorCode::mapping, 0, std::string("no BVH joint for rig joint '") + slot_name(s) +
                   "' (tried " + tried + "; pass a mapping file)"};
    }
    int ancestor = slot_parent(s);
    while (ancestor >= 0 && out.node[ancestor] < 0) ancestor = P::kParents[ancestor];
    if (ancestor >= 0 && !descends_from(clip, out.node[s], out.node[ancestor]))
      return Error{ErrorCode::mapping, 0, std::string("rig joint '") + slot_name(s) + "' maps to '" +
                   clip.nodes[out.node[s]].name + "', which is not below '" +
                   clip.nodes[out.node[ancestor]].name + "' (" + slot_name(ancestor) + ")"};
  }
  return Error{};
}

double detect_scale(const Clip& clip, const Mapping& m) {
  auto bone = [&](int slot) {
    const int n = m.node[slot];
    if (n < 0) return 0.0;
    const double* o = clip.nodes[n].offset;
    return std::sqrt(o[0] * o[0] + o[1] * o[1] + o[2] * o[2]);
  };
  // thigh + shin, measured as the knee's and ankle's offsets (their distance from the parent
  // joint, whatever the pose); about 0.49 of standing height in adults
  const double leg = 0.5 * (bone(P::kRKnee) + bone(P::kRAnkle) + bone(P::kLKnee) + bone(P::kLAnkle));
  if (!(leg > 0)) return 1.0;
  const double height = leg / 0.49;
  const double candidates[] = {1.0, 0.01, 0.001, 0.0254, 0.0254 / 0.45};
  double best = 1.0, best_distance = 1e300;
  for (double c : candidates) {
    const double d = std::fabs(std::log(height * c / 1.7));
    if (d < best_distance) { best_distance = d; best = c; }
  }
  return best;
}

RigMotion retarget(const Clip& clip, const Mapping& mapping, const RetargetOptions& options) {
  const double scale = options.scale > 0 ? options.scale : detect_scale(clip, mapping);
  const uint64_t step = options.frame_step > 0 ? options.frame_step : 1;
  Retargeter rt(clip, mapping, scale);
  RigMotion out;
  for (uint64_t f = 0; f < clip.frames; f += step) out.source_frames.push_back(f);
  const size_t frames = out.source_frames.size();
  std::vector<FrameTargets> all(frames);
  for (size_t k = 0; k < frames; ++k) rt.targets(out.source_frames[k], all[k]);

  // bone lengths: mean distance to the bone's end; unknown ends get the model's, scaled to the body
  double len[P::kJointCount] = {};
  bool known[P::kJointCount] = {};
  for (int j = 0; j < P::kJointCount; ++j) {
    double sum = 0;
    uint64_t count = 0;
    for (const auto& f : all)
      if (f.has[j] && f.has[kBoneChild[j]]) { sum += glm::length(f.t[kBoneChild[j]] - f.t[j]); ++count; }
    if (count > 0) { len[j] = sum / double(count); known[j] = true; }
  }
  const double model_legs = 2.0 * (P::kDefaultBoneLength[1] + P::kDefaultBoneLength[2]);
  const double body = (len[1] + len[2] + len[5] + len[6]) / model_legs;
  for (int j = 0; j < P::kJointCount; ++j)
    if (!known[j]) len[j] = P::kDefaultBoneLength[j] * (body > 0 ? body : 1.0);
  out.len.assign(len, len + P::kJointCount);

  // roll calibration: the average rotation from each driving BVH joint to the anatomical frame
  dquat calibration[P::kJointCount];
  bool calibrated[P::kJointCount] = {};
  for (int j = 0; j < P::kJointCount; ++j) {
    if (rt.orient_node(j) < 0) continue;
    dquat sum(0, 0, 0, 0);
    for (const auto& f : all) {
      dquat g;
      double w;
      if (!Retargeter::geometric_frame(f, j, g, w)) continue;
      dquat c = glm::inverse(f.orient[j]) * g;
      if (glm::dot(sum, c) < 0) c = -c;
      sum += w * c;
    }
    if (glm::length(sum) > 1e-9) { calibration[j] = glm::normalize(sum); calibrated[j] = true; }
  }

  for (int j = 0; j < P::kJointCount; ++j) out.measured[j] = rt.measured(j);
  out.loc.resize(frames * 3);
  out.rot.resize(frames * 80);
  out.off.resize(frames * 12);
  out.targets.resize(frames * 60);
  constexpr int kOrder[P::kJointCount] = {0, 9, 10, 11, 18, 19, 1, 2, 3, 4, 5, 6, 7, 8, 12, 13, 14, 15, 16, 17};
  for (size_t k = 0; k < frames; ++k) {
    const FrameTargets& f = all[k];
    dquat world[P::kJointCount];
    dvec3 pos[P::kJointCount];
    for (int j : kOrder) {
      const int parent = P::kParents[j];
      if (j == P::kPelvis) {
        pos[j] = f.t[j];
      } else if (j == P::kRHip || j == P::kLHip || j == P::kRShoulder || j == P::kLShoulder) {
        const int base = (j == P::kRHip || j == P::kLHip) ? P::kPelvis : P::kBaseNeck;
        pos[j] = f.has[j] ? f.t[j] : pos[base];
        const int o = j == P::kRHip ? 0 : j == P::kLHip ? 1 : j == P::kRShoulder ? 2 : 3;
        const dvec3 off = pos[j] - pos[base];
        for (int c = 0; c < 3; ++c) out.off[12 * k + 3 * o + c] = static_cast<float>(off[c]);
      } else {
        pos[j] = pos[parent] + world[parent] * dvec3(0, len[parent], 0);
      }
      float r[4];
      P::rest_rotation(j, r);
      const dquat rest(r[3], r[0], r[1], r[2]);
      dquat w = calibrated[j] ? f.orient[j] * calibration[j]
                              : (parent < 0 ? dquat(1, 0, 0, 0) : world[parent] * rest);
      const int child = kBoneChild[j];
      if (f.has[child]) {
        const dvec3 d = unit_or_zero(f.t[child] - pos[j]);
        if (glm::length(d) > 0) w = swing(w * dvec3(0, 1, 0), d) * w;
      }
      world[j] = glm::normalize(w);
    }
    float wf[80], local[80];
    for (int j = 0; j < P::kJointCount; ++j) store(world[j], wf + 4 * j);
    P::local_from_world(wf, local);
    for (int j = 0; j < P::kJointCount; ++j) {
      float* q = &out.rot[80 * k + 4 * j];
      const float* prev = k > 0 ? &out.rot[80 * (k - 1) + 4 * j] : nullptr;
      const double d = prev ? double(local[4 * j]) * prev[0] + double(local[4 * j + 1]) * prev[1] +
                                  double(local[4 * j + 2]) * prev[2] + double(local[4 * j + 3]) * prev[3]
                            : double(local[4 * j + 3]);
      const float sign = d < 0 ? -1.0f : 1.0f;  // continuous sign: smoother for zfp and slerp
      for (int c = 0; c < 4; ++c) q[c] = sign * local[4 * j + c];
    }
    for (int c = 0; c < 3; ++c) out.loc[3 * k + c] = static_cast<float>(pos[0][c]);
    for (int j = 0; j < P::kJointCount; ++j)
      for (int c = 0; c < 3; ++c)
        out.targets[60 * k + 3 * j + c] = static_cast<float>(f.has[j] ? f.t[j][c] : 0.0);
  }
  return out;
}

ErrorStats measure(const RigMotion& motion, const float* loc, const float* rot, const float* off,
                   const float* len) {
  ErrorStats stats;
  double sum = 0;
  const size_t frames = motion.source_frames.size();
  float positions[60];
  for (size_t k = 0; k < frames; ++k) {
    P::RigFrame f;
    f.loc = loc + 3 * k;
    f.rot = rot + 80 * k;
    f.off = off ? off + 12 * k : nullptr;
    f.len = len;
    P::forward_kinematics(f, positions, nullptr);
    for (int j = 0; j < P::kJointCount; ++j) {
      if (!motion.measured[j]) continue;
      const float* t = &motion.targets[60 * k + 3 * j];
      const double dx = positions[3 * j] - t[0], dy = positions[3 * j + 1] - t[1], dz = positions[3 * j + 2] - t[2];
      const double e = 100.0 * std::sqrt(dx * dx + dy * dy + dz * dz);
      sum += e;
      if (e > stats.max_cm || std::isnan(e)) stats.max_cm = e;
      ++stats.samples;
    }
  }
  stats.mean_cm = stats.samples ? sum / double(stats.samples) : 0;
  return stats;
}

}  // namespace bvh
}  // namespace tools
}  // namespace rigstream
