// The synthetic match (tools/lib/simulate.h): determinism, valid segments, planted feet,
// plausible bodies and ball, recorded and live streams, and `rigstream simulate`.
#include <catch2/catch.hpp>

#include <chrono>
#include <cmath>
#include <thread>

#include "rigstream/pose.h"
#include "rigstream/segment.h"
#include "manifest.h"
#include "simulate.h"
#include "support/cli_run.h"

namespace sim = rigstream::tools::sim;
namespace P = rigstream::pose;
using rigstream_test::CliTempDir;

namespace {

std::string encode(const rigstream::tools::RawSegment& seg) {
  return rigstream::tools::encode_segment(seg, rigstream::tools::ZfpSettings{});
}

void fk(const sim::Match& m, uint32_t i, float out[60]) {
  P::RigFrame f;
  f.loc = m.player(i).loc;
  f.rot = m.player(i).rot;
  f.off = m.player(i).off;
  f.len = m.bone_lengths(i);
  REQUIRE(P::forward_kinematics(f, out, nullptr));
}

}  // namespace

TEST_CASE("simulate: the same seed gives the same match, another seed another", "[simulate]") {
  sim::Options o;
  o.seed = 7;
  sim::Match a(o), b(o);
  o.seed = 8;
  sim::Match c(o);
  const std::string sa = encode(a.simulate_segment(45)), sb = encode(b.simulate_segment(45));
  CHECK(sa == sb);
  CHECK(sa != encode(c.simulate_segment(45)));
  CHECK(encode(a.simulate_segment(30)) == encode(b.simulate_segment(30)));  // and it continues alike
}

TEST_CASE("simulate: segments decode with 22 humanoids and a ball", "[simulate]") {
  sim::Options o;
  sim::Match m(o);
  m.simulate_segment(30);
  const std::string json = encode(m.simulate_segment(30));
  auto seg = rigstream::decode_segment(reinterpret_cast<const uint8_t*>(json.data()), json.size());
  REQUIRE(seg.ok());
  const auto& s = seg.value();
  CHECK(s.startFrame == 30);
  CHECK(s.endFrame == 59);
  CHECK(s.fps == 30);
  REQUIRE(s.rigs.size() == 23);
  int home = 0, away = 0;
  for (size_t i = 0; i < 22; ++i) {
    const rigstream::Rig& r = s.rigs[i];
    CHECK(r.type == "humanoid");
    CHECK(r.numRot == 20);
    CHECK(r.numOff == 4);
    CHECK(r.numLen == 20);
    CHECK(r.field(rigstream::Field::boneRot).count == 30 * 80);
    home += r.id.rfind("home-", 0) == 0;
    away += r.id.rfind("away-", 0) == 0;
  }
  CHECK(home == 11);
  CHECK(away == 11);
  CHECK(s.rigs[22].type == "ball");
  CHECK(s.rigs[22].numRot == 1);
  CHECK(s.rigs[22].field(rigstream::Field::loc).count == 90);
}

TEST_CASE("simulate: planted feet do not slide, bodies and ball stay plausible", "[simulate]") {
  sim::Options o;
  o.seed = 3;
  sim::Match m(o);
  const uint32_t n = m.player_count();
  REQUIRE(n == 22);
  const int kToe[2] = {P::kRToeBase, P::kLToeBase};
  std::vector<float> prev(n * 6, 0.0f);
  std::vector<bool> was_down(n * 2, false);
  double worst_slide = 0, distance = 0;  // distance: the ball's, along the ground
  uint64_t planted_samples = 0, foot_samples = 0, planted_targets = 0, unreached = 0;
  double min_height = 9, max_height = 0;
  float last_ball[3] = {0, 0, 0};
  double rolling_checks = 0, rolling_ok = 0;
  float prev_ball_q[4] = {0, 0, 0, 1};
  bool all_finite = true, inside = true;
  const int frames = 900;  // 30 s
  for (int f = 0; f < frames; ++f) {
    m.step();
    for (uint32_t i = 0; i < n; ++i) {
      float p[60];
      fk(m, i, p);
      for (float v : p) all_finite = all_finite && std::isfinite(v);
      for (int k = 0; k < 2; ++k) {
        const float* t = p + 3 * kToe[k];
        const bool down = t[1] < 0.0255f;  // sole height 2.5 cm: on the ground
        ++foot_samples;
        if (down && was_down[2 * i + k]) {
          worst_slide = std::max(worst_slide, double(std::hypot(t[0] - prev[6 * i + 3 * k], t[2] - prev[6 * i + 3 * k + 2])));
          ++planted_samples;
        }
        was_down[2 * i + k] = down;
        if (m.foot_height(i, k) == 0.025f) {  // planted: the leg must reach it
          ++planted_targets;
          if (t[1] - 0.025f > 0.005f) ++unreached;
        }
        std::copy(t, t + 3, &prev[6 * i + 3 * k]);
      }
      if (f == 0) {  // standing height: head top over the lowest foot point
        const float* len = m.bone_lengths(i);
        const double top = p[3 * P::kBaseHead + 1] + len[P::kBaseHead];
        min_height = std::min(min_height, top);
        max_height = std::max(max_height, top);
      }
      inside = inside && std::fabs(m.player(i).loc[0]) < 56.0f && std::fabs(m.player(i).loc[2]) < 38.0f;
    }
    const float* b = m.ball().loc;
    CHECK(b[1] >= 0.109f);
    CHECK(std::fabs(b[0]) < 53.5f);
    CHECK(std::fabs(b[2]) < 35.0f);
    // rolling without slipping: angle turned = distance / radius
    const double moved = std::hypot(b[0] - last_ball[0], b[2] - last_ball[2]);
    const float* q = m.ball().rot;
    const double d = std::fabs(q[0] * prev_ball_q[0] + q[1] * prev_ball_q[1] + q[2] * prev_ball_q[2] + q[3] * prev_ball_q[3]);
    const double turned = 2 * std::acos(std::min(1.0, d));
    if (f > 0 && b[1] < 0.111f && last_ball[1] < 0.111f && moved > 0.05 && moved < 0.3) {
      ++rolling_checks;
      if (std::fabs(turned - moved / 0.11) < 0.05 * moved / 0.11 + 0.01) ++rolling_ok;
    }
    distance += moved;
    std::copy(b, b + 3, last_ball);
    std::copy(q, q + 4, prev_ball_q);
  }
  CHECK(all_finite);
  CHECK(inside);                                  // players stay on (or just off) the pitch
  CHECK(worst_slide < 0.002);                     // < 2 mm per frame while on the ground
  CHECK(planted_samples > foot_samples / 4);      // feet do spend time on the ground
  CHECK(unreached < planted_targets / 200);       // the leg reaches a planted foot (> 99.5%)
  CHECK(min_height > 1.6);
  CHECK(max_height < 2.0);
  CHECK(distance > 50);                           // the ball is played around
  REQUIRE(rolling_checks > 30);
  CHECK(rolling_ok > 0.9 * rolling_checks);
}

TEST_CASE("simulate: gait follows the root speed (runners take longer, faster strides)", "[simulate]") {
  sim::Options o;
  sim::Match m(o);
  const uint32_t n = m.player_count();
  // per player: distance travelled and touch-downs counted over 20 s
  std::vector<double> dist(n, 0);
  std::vector<int> steps(n, 0);
  std::vector<bool> down(2 * n, true);
  std::vector<float> last(2 * n, 0);
  m.step();  // the first frame: states are defined from here on
  for (uint32_t i = 0; i < n; ++i) { last[2 * i] = m.player(i).loc[0]; last[2 * i + 1] = m.player(i).loc[2]; }
  for (int f = 0; f < 600; ++f) {
    m.step();
    for (uint32_t i = 0; i < n; ++i) {
      const float* l = m.player(i).loc;
      dist[i] += std::hypot(l[0] - last[2 * i], l[2] - last[2 * i + 1]);
      last[2 * i] = l[0];
      last[2 * i + 1] = l[2];
      for (int k = 0; k < 2; ++k) {
        const bool d = m.foot_height(i, k) < 0.0255f;
        if (d && !down[2 * i + k]) ++steps[i];
        down[2 * i + k] = d;
      }
    }
  }
  int slowest = -1, fastest = -1;
  for (uint32_t i = 0; i < n; ++i) {
    INFO("player " << i << " distance " << dist[i] << " steps " << steps[i]);
    if (dist[i] < 20) continue;
    const double step_length = dist[i] / std::max(1, steps[i]);
    CHECK(step_length > 0.4);   // no shuffling on the spot
    CHECK(step_length < 2.4);   // and no impossible strides
    if (slowest < 0 || dist[i] < dist[slowest]) slowest = static_cast<int>(i);
    if (fastest < 0 || dist[i] > dist[fastest]) fastest = static_cast<int>(i);
  }
  REQUIRE(slowest >= 0);
  REQUIRE(dist[fastest] > 1.5 * dist[slowest]);
  // more ground covered in the same time: longer steps, not only more of them
  CHECK(dist[fastest] / steps[fastest] > 1.2 * dist[slowest] / steps[slowest]);
}

TEST_CASE("simulate: recorded stream writes segments and a final manifest", "[simulate]") {
  CliTempDir dir;
  sim::Options o;
  o.seconds = 2;
  o.segment_seconds = 0.5;
  sim::Report report;
  std::string error;
  REQUIRE(sim::run(o, dir.path(), report, error));
  CHECK(report.frames == 60);
  CHECK(report.segments == 4);
  const std::string manifest = rigstream_test::cli_read_file(dir.file("manifest.json"));
  CHECK(manifest.rfind("{\"version\":1,\"type\":\"recorded\",\"fps\":30,\"segments\":[", 0) == 0);
  CHECK(manifest.find("{\"uri\":\"seg-00003.json\",\"startFrame\":45,\"endFrame\":59}") != std::string::npos);
  CHECK(manifest.find("\"endList\":true") != std::string::npos);
  const std::string last = rigstream_test::cli_read_file(dir.file("seg-00003.json"));
  CHECK(rigstream::decode_segment(reinterpret_cast<const uint8_t*>(last.data()), last.size()).ok());
  o.seconds = 0;
  CHECK_FALSE(sim::run(o, dir.path(), report, error));  // a recording needs a length
  CHECK(!error.empty());
}

TEST_CASE("simulate: live stream keeps the manifest open until it ends", "[simulate][live]") {
  CliTempDir dir;
  sim::Options o;
  o.live = true;
  o.seconds = 2.5;
  o.segment_seconds = 0.25;
  o.window = 3;
  sim::Report report;
  std::string error;
  bool ok = false;
  std::thread writer([&] { ok = sim::run(o, dir.path(), report, error); });
  std::string seen;
  for (int tries = 0; tries < 400 && seen.empty(); ++tries) {  // wait for the first publication
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    seen = rigstream_test::cli_read_file(dir.file("manifest.json"));
  }
  writer.join();
  REQUIRE(ok);
  REQUIRE(!seen.empty());
  CHECK(seen.find("\"type\":\"live\"") != std::string::npos);
  CHECK(seen.find("\"endList\":false") != std::string::npos);
  const std::string final_manifest = rigstream_test::cli_read_file(dir.file("manifest.json"));
  CHECK(final_manifest.find("\"endList\":true") != std::string::npos);
  // One stream identity for the whole run (a restarted simulator writes a new one).
  const size_t at = seen.find("\"stream\":\"");
  REQUIRE(at != std::string::npos);
  const std::string stream = seen.substr(at, seen.find('"', at + 10) + 1 - at);
  CHECK(final_manifest.find(stream) != std::string::npos);
  CHECK(rigstream::tools::new_stream_id() != rigstream::tools::new_stream_id());
  CHECK(report.segments == 10);
  // the window lists the newest three only
  CHECK(final_manifest.find("seg-00009.json") != std::string::npos);
  CHECK(final_manifest.find("seg-00007.json") != std::string::npos);
  CHECK(final_manifest.find("seg-00006.json") == std::string::npos);
}

TEST_CASE("rigstream simulate: usage errors and a recording", "[simulate][cli]") {
  CliTempDir dir;
  CHECK(rigstream_test::run_cli(dir, {"simulate"}).status == 2);
  CHECK(rigstream_test::run_cli(dir, {"simulate", "--out", dir.file("x"), "--players", "0"}).status == 2);
  CHECK(rigstream_test::run_cli(dir, {"simulate", "--out", dir.file("x"), "--seconds", "abc"}).status == 2);
  CHECK(rigstream_test::run_cli(dir, {"simulate", "--out", dir.file("x"), "--seconds", "0"}).status == 2);
  rigstream_test::cli_write_file(dir.file("file"), "not a directory");
  auto r = rigstream_test::run_cli(dir, {"simulate", "--out", dir.file("file"), "--seconds", "1"});
  CHECK(r.status == 1);
  REQUIRE(r.err_lines().size() == 1);
  CHECK(r.err_lines()[0].find("rigstream: error: ") == 0);
  r = rigstream_test::run_cli(dir, {"simulate", "--out", dir.file("rec"), "--seconds", "1", "--players", "6", "--seed", "5"});
  CHECK(r.status == 0);
  r = rigstream_test::run_cli(dir, {"info", dir.file("rec/seg-00000.json")});
  CHECK(r.status == 0);
  const std::string seg = rigstream_test::cli_read_file(dir.file("rec/seg-00000.json"));
  auto decoded = rigstream::decode_segment(reinterpret_cast<const uint8_t*>(seg.data()), seg.size());
  REQUIRE(decoded.ok());
  CHECK(decoded.value().rigs.size() == 7);
}
