// BVH parsing, mapping, retargeting and conversion (tools/lib/bvh.h), and `rigstream bvh`.
// Round trips use the shared CMU clips: BVH -> segments (libzfp) -> decode_segment -> pose FK,
// compared with the BVH's own forward kinematics computed here.
#include <catch2/catch.hpp>

#include <dirent.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "bvh.h"
#include "simulate.h"
#include "rigstream/pose.h"
#include "rigstream/segment.h"
#include "support/cli_run.h"

namespace bvh = rigstream::tools::bvh;
using rigstream_test::CliTempDir;

namespace {

// Two joints: a root with every channel and a child with an End Site.
std::string two_joint_bvh(const std::string& root_channels, const std::string& values,
                          const std::string& newline = "\n") {
  const std::string n = newline;
  return "HIERARCHY" + n + "ROOT Hips" + n + "{" + n + "\tOFFSET 0 0 0" + n +
         "\tCHANNELS " + root_channels + n + "\tJOINT Child" + n + "\t{" + n +
         "\t\tOFFSET 1 0 0" + n + "\t\tCHANNELS 3 Zrotation Xrotation Yrotation" + n +
         "\t\tEnd Site" + n + "\t\t{" + n + "\t\t\tOFFSET 0 2 0" + n + "\t\t}" + n + "\t}" + n +
         "}" + n + "MOTION" + n + "Frames: 1" + n + "Frame Time: 0.0333333" + n + values + n;
}

void check_point(const std::vector<double>& pos, size_t node, double x, double y, double z) {
  CHECK(pos[3 * node] == Approx(x).margin(1e-5));
  CHECK(pos[3 * node + 1] == Approx(y).margin(1e-5));
  CHECK(pos[3 * node + 2] == Approx(z).margin(1e-5));
}

bvh::Error parse_text(const std::string& text, bvh::Clip& clip) { return bvh::parse(text, clip); }

std::vector<std::string> shared_clips() {
  std::vector<std::string> out;
  const std::string dir = std::string(RIGSTREAM_SHARED_DATA) + "/mocap";
  if (DIR* d = opendir(dir.c_str())) {
    while (dirent* e = readdir(d)) {
      const std::string name = e->d_name;
      if (name.size() > 4 && name.compare(name.size() - 4, 4, ".bvh") == 0) out.push_back(dir + "/" + name);
    }
    closedir(d);
  }
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace

TEST_CASE("BVH: hierarchy, End Site and the listed channel order", "[bvh]") {
  bvh::Clip clip;
  // R = Rx(90) * Ry(90): the child offset (1,0,0) goes to (0,1,0); the other order to (0,0,-1)
  REQUIRE(parse_text(two_joint_bvh("6 Xposition Yposition Zposition Xrotation Yrotation Zrotation", "10 20 30 90 90 0 0 0 0"), clip).ok());
  REQUIRE(clip.nodes.size() == 3);
  CHECK(clip.nodes[2].end_site);
  CHECK(clip.nodes[2].name == "Child/End");
  CHECK(clip.channel_count == 9);
  CHECK(clip.nodes[1].first_channel == 6);
  std::vector<double> pos, rot;
  bvh::forward_kinematics(clip, 0, pos, rot);
  check_point(pos, 0, 10, 20, 30);  // position channels add to OFFSET
  check_point(pos, 1, 10, 21, 30);
  REQUIRE(parse_text(two_joint_bvh("6 Xposition Yposition Zposition Yrotation Xrotation Zrotation", "0 0 0 90 90 0 0 0 0"), clip).ok());
  bvh::forward_kinematics(clip, 0, pos, rot);
  check_point(pos, 1, 0, 0, -1);
  // the child's own rotation turns its End Site: Zrotation 90 takes (0,2,0) to (-2,0,0)
  REQUIRE(parse_text(two_joint_bvh("3 Xposition Yposition Zposition", "0 0 0 90 0 0"), clip).ok());
  bvh::forward_kinematics(clip, 0, pos, rot);
  check_point(pos, 2, -1, 0, 0);
}

TEST_CASE("BVH: CRLF, tabs, exponents and angles past 360 parse alike", "[bvh]") {
  bvh::Clip lf, crlf;
  REQUIRE(parse_text(two_joint_bvh("3 Zrotation Yrotation Xrotation", "450 0 0 1e1 -0.5E+1 0"), lf).ok());
  REQUIRE(parse_text(two_joint_bvh("3 Zrotation Yrotation Xrotation", "450 0 0 1e1 -0.5E+1 0", "\r\n"), crlf).ok());
  CHECK(lf.motion == crlf.motion);
  CHECK(lf.motion[3] == 10.0f);
  std::vector<double> pos, rot;
  bvh::forward_kinematics(lf, 0, pos, rot);
  check_point(pos, 1, 0, 1, 0);  // 450 degrees about Z = 90
  std::string text = two_joint_bvh("3 Zrotation Yrotation Xrotation", "0 0 0 0 0 0");
  text.replace(text.find("Frame Time: "), 12, "Frame Time:\t");
  REQUIRE(parse_text(text, lf).ok());
  CHECK(lf.frame_time == Approx(0.0333333));
}

TEST_CASE("BVH: bad files give the error code and line", "[bvh]") {
  bvh::Clip clip;
  const std::string good = two_joint_bvh("3 Zrotation Yrotation Xrotation", "0 0 0 0 0 0");
  auto with = [&good](const std::string& from, const std::string& to) {
    std::string t = good;
    const size_t at = t.find(from);
    REQUIRE(at != std::string::npos);
    t.replace(at, from.size(), to);
    return t;
  };
  struct Case { std::string text; bvh::ErrorCode code; int line; };
  const std::vector<Case> cases = {
      {"", bvh::ErrorCode::syntax, 0},
      {"ROOT Hips\n", bvh::ErrorCode::syntax, 1},
      {with("Zrotation Yrotation", "Zrotation Wrotation"), bvh::ErrorCode::bad_channel, 5},
      {with("CHANNELS 3 Zrotation Yrotation", "CHANNELS 4 Zrotation Yrotation"), bvh::ErrorCode::bad_channel, 5},
      {with("CHANNELS 3 Zrotation Yrotation Xrotation", "CHANNELS 9 Zrotation Yrotation Xrotation"), bvh::ErrorCode::bad_channel, 5},
      {with("CHANNELS 3 Zrotation Yrotation Xrotation", "CHANNELS 2 Zrotation Zrotation"), bvh::ErrorCode::bad_channel, 5},
      {with("OFFSET 1 0 0", "OFFSET 1 x 0"), bvh::ErrorCode::bad_number, 8},
      {with("OFFSET 1 0 0", "OFFSET 1 0"), bvh::ErrorCode::syntax, 8},
      {with("0 0 0 0 0 0\n", "0 0 0 0 0\n"), bvh::ErrorCode::count_mismatch, 19},
      {with("0 0 0 0 0 0\n", "0 0 0 0 nan 0\n"), bvh::ErrorCode::bad_number, 19},
      {with("0 0 0 0 0 0\n", "0 0 0 0 1.2.3 0\n"), bvh::ErrorCode::bad_number, 19},
      {with("0 0 0 0 0 0\n", "0 0 0 0 0 0\n0 0 0 0 0 0\n"), bvh::ErrorCode::count_mismatch, 20},
      {with("Frames: 1", "Frames: 3"), bvh::ErrorCode::count_mismatch, 19},
      {with("Frames: 1", "Frames: -3"), bvh::ErrorCode::syntax, 17},
      {with("Frames: 1", "Frames: 99999999999"), bvh::ErrorCode::limit_exceeded, 17},
      {with("Frame Time: 0.0333333", "Frame Time: 0"), bvh::ErrorCode::syntax, 18},
      {with("\t\t\tOFFSET 0 2 0", "\t\t\tCHANNELS 1 Xrotation"), bvh::ErrorCode::syntax, 12},
      {good.substr(0, good.find("MOTION")), bvh::ErrorCode::syntax, 15},
      {good.substr(0, good.find("\t}\n}")), bvh::ErrorCode::syntax, 13},
      {with("MOTION", "ROOT Again"), bvh::ErrorCode::syntax, 16},
  };
  for (const Case& c : cases) {
    INFO(c.text);
    const bvh::Error e = parse_text(c.text, clip);
    CHECK(e.code == c.code);
    CHECK(e.line == c.line);
    CHECK_FALSE(e.message.empty());
    CHECK(clip.nodes.empty());  // nothing half-parsed is left behind
  }
  bvh::ParseLimits small;
  small.max_nodes = 2;
  CHECK(bvh::parse(good, clip, small).code == bvh::ErrorCode::limit_exceeded);
  CHECK(bvh::load("/nonexistent/clip.bvh", clip).code == bvh::ErrorCode::io);
}

TEST_CASE("BVH mapping: name table, mapping file, errors", "[bvh]") {
  const auto clips = shared_clips();
  REQUIRE(!clips.empty());
  bvh::Clip clip;
  const std::string walk = std::string(RIGSTREAM_SHARED_DATA) + "/mocap/cmu_12_03_walk.bvh";
  REQUIRE(bvh::load(walk, clip).ok());
  bvh::Mapping m;
  REQUIRE(bvh::resolve_mapping(clip, "", m).ok());
  auto name = [&](int slot) { return m.node[slot] >= 0 ? clip.nodes[m.node[slot]].name : std::string("-"); };
  CHECK(name(rigstream::pose::kPelvis) == "Hips");
  CHECK(name(rigstream::pose::kRHip) == "RightUpLeg");
  CHECK(name(rigstream::pose::kLToeBase) == "LeftToeBase");
  CHECK(name(rigstream::pose::kSpine3) == "Spine");  // CMU: LowerBack is spine2
  CHECK(name(rigstream::pose::kRShoulder) == "RightArm");
  CHECK(name(bvh::kTipHead) == "Head/End");
  CHECK(bvh::detect_scale(clip, m) == Approx(0.0254 / 0.45));
  bvh::Error e;

  // a mapping file overrides the table; '-' unmaps; comments and '=' are optional
  REQUIRE(bvh::resolve_mapping(clip, "# custom\nspine2 = -\nrWrist RightFingerBase  # comment\nheadTip -\n", m).ok());
  CHECK(m.node[rigstream::pose::kSpine2] == -1);  // placed between pelvis and spine3
  CHECK(name(rigstream::pose::kRWrist) == "RightFingerBase");
  CHECK(m.node[bvh::kTipHead] == -1);
  e = bvh::resolve_mapping(clip, "spine4 = Neck\n", m);  // the shoulders are not below Neck
  CHECK(e.code == bvh::ErrorCode::mapping);
  CHECK(e.message.find("rShoulder") != std::string::npos);
  e = bvh::resolve_mapping(clip, "\nelbow = RightForeArm\n", m);
  CHECK(e.code == bvh::ErrorCode::mapping);
  CHECK(e.line == 2);
  e = bvh::resolve_mapping(clip, "rKnee = NoSuchJoint\n", m);
  CHECK(e.code == bvh::ErrorCode::mapping);
  CHECK(e.line == 1);
  e = bvh::resolve_mapping(clip, "rKnee = -\n", m);  // a required joint left unmapped
  CHECK(e.code == bvh::ErrorCode::mapping);
  CHECK(e.message.find("rKnee") != std::string::npos);
  e = bvh::resolve_mapping(clip, "rKnee = LeftLeg\n", m);  // not below rHip's joint
  CHECK(e.code == bvh::ErrorCode::mapping);
  bvh::Clip tiny;
  REQUIRE(parse_text(two_joint_bvh("3 Zrotation Yrotation Xrotation", "0 0 0 0 0 0"), tiny).ok());
  e = bvh::resolve_mapping(tiny, "", m);
  CHECK(e.code == bvh::ErrorCode::mapping);
  CHECK(e.message.find("rHip") != std::string::npos);
}

TEST_CASE("BVH retargeting: knees and elbows bend the right way, the body faces its walk", "[bvh]") {
  bvh::Clip clip;
  REQUIRE(bvh::load(std::string(RIGSTREAM_SHARED_DATA) + "/mocap/cmu_12_03_walk.bvh", clip).ok());
  bvh::Mapping m;
  REQUIRE(bvh::resolve_mapping(clip, "", m).ok());
  bvh::RetargetOptions o;
  o.frame_step = 4;
  const bvh::RigMotion r = bvh::retarget(clip, m, o);
  const size_t frames = r.source_frames.size();
  REQUIRE(frames == (clip.frames + 3) / 4);
  // docs/skeleton.md's leg frame is rotZ(pi): a knee bends backwards with a negative angle about local X,
  // an elbow forwards with a positive one (pose tests check the sign convention by hand)
  double knee_x = 0, knee_off_axis = 0, elbow_x = 0, facing = 0;
  int moving = 0;
  for (size_t k = 0; k < frames; ++k) {
    for (int knee : {rigstream::pose::kRKnee, rigstream::pose::kLKnee}) {
      const float* q = &r.rot[80 * k + 4 * knee];
      const float s = q[3] < 0 ? -1.0f : 1.0f;
      knee_x += s * q[0];
      knee_off_axis += std::fabs(q[1]) + std::fabs(q[2]);
    }
    for (int elbow : {rigstream::pose::kRElbow, rigstream::pose::kLElbow}) {
      const float* q = &r.rot[80 * k + 4 * elbow];
      elbow_x += (q[3] < 0 ? -1.0f : 1.0f) * q[0];
    }
    if (k + 1 < frames) {
      const double vx = r.loc[3 * (k + 1)] - r.loc[3 * k], vz = r.loc[3 * (k + 1) + 2] - r.loc[3 * k + 2];
      const double speed = std::hypot(vx, vz);
      if (speed > 0.01) {
        const float* q = &r.rot[80 * k];  // W_0 = q_0: where +Z (forward) goes
        const double fx = 2 * (q[0] * q[2] + q[3] * q[1]), fz = 1 - 2 * (q[0] * q[0] + q[1] * q[1]);
        facing += (fx * vx + fz * vz) / (speed * std::hypot(fx, fz));
        ++moving;
      }
    }
  }
  CHECK(knee_x / frames < -0.3);                // about 35 degrees on average, the right way
  CHECK(knee_off_axis < 0.2 * std::fabs(knee_x));  // a hinge: little twist or sideways bend
  CHECK(elbow_x / frames > 0.2);
  REQUIRE(moving > frames / 2);
  CHECK(facing / moving > 0.9);
  // sign continuity: consecutive quaternions never flip hemisphere
  for (size_t k = 1; k < frames; ++k)
    for (int j = 0; j < 20; ++j) {
      double d = 0;
      for (int c = 0; c < 4; ++c) d += r.rot[80 * k + 4 * j + c] * r.rot[80 * (k - 1) + 4 * j + c];
      CHECK(d > 0);
    }
}

TEST_CASE("BVH round trip on every shared clip: segment, decode, FK within the targets", "[bvh][mocap]") {
  const auto clips = shared_clips();
  REQUIRE(clips.size() >= 9);
  for (const std::string& path : clips) {
    INFO(path);
    bvh::Clip clip;
    REQUIRE(bvh::load(path, clip).ok());
    CliTempDir dir;
    bvh::ConvertOptions options;  // defaults: 30 fps, 1 s segments, zfp accuracy 1e-4
    bvh::ConvertReport report;
    const bvh::Error e = bvh::convert_clip(clip, dir.path(), options, report);
    REQUIRE(e.ok());
    CHECK(report.after_zfp.mean_cm < 1.0);
    CHECK(report.after_zfp.max_cm < 3.0);
    CHECK(report.after_zfp.samples > 0);
    CHECK(report.fields[1].compressed_bytes < report.fields[1].raw_bytes);

    // independent check: the BVH's FK here against pose FK of the decoded files
    bvh::Mapping m;
    REQUIRE(bvh::resolve_mapping(clip, "", m).ok());
    const double scale = bvh::detect_scale(clip, m);
    const uint64_t step = static_cast<uint64_t>(std::lround(1.0 / clip.frame_time / 30.0));
    const std::string manifest = rigstream_test::cli_read_file(dir.file("manifest.json"));
    CHECK(manifest.find("\"endList\":true") != std::string::npos);
    double worst = 0;
    std::vector<double> pos, rot;
    for (uint64_t s = 0; s < report.segments; ++s) {
      const std::string json = rigstream_test::cli_read_file(dir.file(rigstream::tools::segment_uri(s)));
      auto seg = rigstream::decode_segment(reinterpret_cast<const uint8_t*>(json.data()), json.size());
      REQUIRE(seg.ok());
      const rigstream::Rig& rig = seg.value().rigs.at(0);
      REQUIRE(rig.numRot == 20);
      const float* loc = seg.value().data(rig.field(rigstream::Field::loc));
      const float* q = seg.value().data(rig.field(rigstream::Field::boneRot));
      const float* off = seg.value().data(rig.field(rigstream::Field::boneOff));
      const float* len = seg.value().data(rig.field(rigstream::Field::boneLen));
      for (uint64_t f = 0; f < rig.frame_count(); f += 7) {
        const uint64_t frame = static_cast<uint64_t>(rig.startFrame) + f;
        bvh::forward_kinematics(clip, frame * step, pos, rot);
        rigstream::pose::RigFrame rf;
        rf.loc = loc + 3 * f; rf.rot = q + 80 * f; rf.off = off + 12 * f; rf.len = len;
        float p[60];
        REQUIRE(rigstream::pose::forward_kinematics(rf, p, nullptr));
        for (int j = 0; j < 20; ++j) {
          const int n = m.node[j];
          if (n < 0) continue;
          const double dx = p[3 * j] - scale * pos[3 * n], dy = p[3 * j + 1] - scale * pos[3 * n + 1],
                       dz = p[3 * j + 2] - scale * pos[3 * n + 2];
          worst = std::max(worst, 100 * std::sqrt(dx * dx + dy * dy + dz * dz));
        }
      }
    }
    CHECK(worst < 3.0);
    CHECK(worst <= report.after_zfp.max_cm + 1e-3);
  }
}

TEST_CASE("BVH conversion: frame rate, segment length, unsupported rates", "[bvh]") {
  bvh::Clip clip;
  REQUIRE(bvh::load(std::string(RIGSTREAM_SHARED_DATA) + "/mocap/cmu_02_03_run_jog_iclone60.bvh", clip).ok());
  CliTempDir dir;
  bvh::ConvertOptions o;
  o.fps = 60;
  o.segment_seconds = 0.5;
  bvh::ConvertReport r;
  REQUIRE(bvh::convert_clip(clip, dir.path(), o, r).ok());
  CHECK(r.frames == clip.frames);        // 60 fps clip kept at 60
  CHECK(r.segments == (clip.frames + 29) / 30);
  o.fps = 45;                            // does not divide 60
  const bvh::Error e = bvh::convert_clip(clip, dir.path(), o, r);
  CHECK(e.code == bvh::ErrorCode::count_mismatch);
}

TEST_CASE("rigstream bvh: exit codes and one error line", "[bvh][cli]") {
  CliTempDir dir;
  rigstream_test::cli_write_file(dir.file("bad.bvh"), "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0\n");
  auto r = rigstream_test::run_cli(dir, {"bvh", dir.file("bad.bvh"), "--out", dir.file("out")});
  CHECK(r.status == 1);
  CHECK(r.out.empty());
  REQUIRE(r.err_lines().size() == 1);
  CHECK(r.err_lines()[0].find("rigstream: error: ") == 0);
  CHECK(r.err_lines()[0].find("line 4: OFFSET expects 3 numbers") != std::string::npos);
  CHECK(rigstream_test::run_cli(dir, {"bvh", dir.file("bad.bvh")}).status == 2);             // no --out
  CHECK(rigstream_test::run_cli(dir, {"bvh", "--out", dir.file("o")}).status == 2);         // no clip
  CHECK(rigstream_test::run_cli(dir, {"bvh", "x.bvh", "--out", "o", "--fps"}).status == 2); // missing value
  CHECK(rigstream_test::run_cli(dir, {"bvh", "x.bvh", "--out", "o", "--bogus"}).status == 2);
  const std::string walk = std::string(RIGSTREAM_SHARED_DATA) + "/mocap/cmu_12_03_walk.bvh";
  r = rigstream_test::run_cli(dir, {"bvh", walk, "--out", dir.file("walk"), "--report"});
  CHECK(r.status == 0);
  CHECK(r.out.find("| cmu_12_03_walk | 142 | 30 |") != std::string::npos);
  const std::string manifest = rigstream_test::cli_read_file(dir.file("walk/manifest.json"));
  CHECK(manifest.find("{\"uri\":\"seg-00004.json\",\"startFrame\":120,\"endFrame\":141}") != std::string::npos);
  // dump of a written segment decodes through the CLI too
  r = rigstream_test::run_cli(dir, {"dump", dir.file("walk/seg-00000.json")});
  CHECK(r.status == 0);
  CHECK(r.out.find("\"id\":\"cmu_12_03_walk\"") != std::string::npos);
}

TEST_CASE("BVH: hostile input never crashes (mutations, truncation, deep nesting)", "[bvh][hostile]") {
  std::string base = rigstream_test::cli_read_file(std::string(RIGSTREAM_SHARED_DATA) + "/mocap/cmu_12_03_walk.bvh");
  REQUIRE(base.size() > 10000);
  // keep the hierarchy and a few motion lines so each mutation parses quickly
  size_t cut = base.find("MOTION");
  REQUIRE(cut != std::string::npos);
  for (int lines = 0; lines < 6 && cut != std::string::npos; ++lines) cut = base.find('\n', cut + 1);
  std::string head = base.substr(0, cut + 1);
  head.replace(head.find("Frames: 566"), 11, "Frames: 3");
  bvh::Clip clip;
  REQUIRE(parse_text(head, clip).ok());
  uint64_t state = 12345;
  auto next = [&state] { state = state * 6364136223846793005ull + 1442695040888963407ull; return state >> 33; };
  const char kBytes[] = "{} \n\r\t-.e0123456789XYZxyzJOINTEndSiteOFFSETCHANNELSrotationposition#:";
  int parsed = 0, rejected = 0;
  for (int round = 0; round < 600; ++round) {
    std::string text = head;
    const int edits = 1 + static_cast<int>(next() % 4);
    for (int e = 0; e < edits; ++e) {
      const size_t at = next() % text.size();
      switch (next() % 4) {
        case 0: text[at] = kBytes[next() % (sizeof kBytes - 1)]; break;
        case 1: text.erase(at, 1 + next() % 8); break;
        case 2: text.insert(at, 1, kBytes[next() % (sizeof kBytes - 1)]); break;
        default: text.resize(at); break;
      }
      if (text.empty()) text = "x";
    }
    const bvh::Error err = parse_text(text, clip);
    if (!err.ok()) {
      ++rejected;
      CHECK(!err.message.empty());
      continue;
    }
    ++parsed;
    bvh::Mapping m;
    if (bvh::resolve_mapping(clip, "", m).ok() && clip.frames > 0) {
      const bvh::RigMotion r = bvh::retarget(clip, m, bvh::RetargetOptions{});
      CHECK(r.rot.size() == 80 * clip.frames);
    }
  }
  CHECK(rejected > 100);  // most mutations break the file, and say so
  CHECK(parsed > 10);     // some only change numbers

  // nesting as deep as the joint limit allows, then one deeper
  auto nested = [](int depth) {
    std::string t = "HIERARCHY\nROOT r\n{\nOFFSET 0 0 0\nCHANNELS 1 Xrotation\n";
    for (int i = 0; i < depth; ++i) t += "JOINT j" + std::to_string(i) + "\n{\nOFFSET 0 1 0\nCHANNELS 1 Zrotation\n";
    t += "End Site\n{\nOFFSET 0 1 0\n}\n";
    for (int i = 0; i < depth; ++i) t += "}\n";
    t += "}\nMOTION\nFrames: 1\nFrame Time: 0.01\n";
    for (int i = 0; i <= depth; ++i) t += "0 ";
    return t + "\n";
  };
  CHECK(parse_text(nested(4000), clip).ok());
  CHECK(parse_text(nested(5000), clip).code == bvh::ErrorCode::limit_exceeded);
}
