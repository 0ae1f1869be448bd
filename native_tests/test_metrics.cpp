// rigstream::MotionMetrics (rigstream/metrics.h) against independent calculations.
//
// Every test input is a real segment: synthetic paths of known length and speed (a geometry
// parametrised by arc length, driven by a piecewise-linear speed profile) compressed by libzfp in
// reversible mode, so the decoded positions are the float32 positions exactly. Expected values
// come from the analytic paths (length, top speed, sprint count) or from direct computation over
// the positions (teams, heatmaps), never from the metrics code.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "encoder.h"
#include "rigstream/metrics.h"
#include "rigstream/segment.h"
#include "support/cli_run.h"

namespace {

using rigstream::MetricsOptions;
using rigstream::MotionMetrics;
using rigstream::RigMetrics;
using rigstream::Segment;
using rigstream::TeamMetrics;

constexpr double kFps = 30;
constexpr double kPi = 3.14159265358979323846;

// Speed from v0 to v1 (m/s), linearly, over `seconds`.
struct Piece {
  double seconds, v0, v1;
};

// Distance along the path after t seconds of a speed profile.
double arc_at(const std::vector<Piece>& profile, double t) {
  double s = 0;
  for (const Piece& p : profile) {
    const double d = std::min(t, p.seconds);
    s += p.v0 * d + (p.v1 - p.v0) * d * d / (2 * p.seconds);
    t -= d;
    if (t <= 0) break;
  }
  return s;
}

double profile_seconds(const std::vector<Piece>& profile) {
  double t = 0;
  for (const Piece& p : profile) t += p.seconds;
  return t;
}

double top_of(const std::vector<Piece>& profile) {
  double top = 0;
  for (const Piece& p : profile) top = std::max({top, p.v0, p.v1});
  return top;
}

using Geometry = std::function<std::pair<double, double>(double s)>;  // arc length -> (x, z)

Geometry line(double x0, double z0, double angle) {
  return [=](double s) { return std::make_pair(x0 + s * std::cos(angle), z0 + s * std::sin(angle)); };
}
Geometry circle(double r) {
  return [=](double s) { return std::make_pair(r * std::cos(s / r), r * std::sin(s / r)); };
}
Geometry shuttle(double leg) {  // out and back along x, turning on the spot
  return [=](double s) {
    const double m = std::fmod(s, 2 * leg);
    return std::make_pair(m <= leg ? m : 2 * leg - m, 5.0);
  };
}

// A rig over frames [first, last] (frame 0 is t = 0). `position` may be replaced per frame.
struct Track {
  std::string id, type = "humanoid";
  int64_t first = 0, last = 0;
  std::function<std::pair<double, double>(int64_t frame)> position;
};

Track moving(const std::string& id, int64_t first, int64_t last, Geometry g, std::vector<Piece> profile) {
  Track t;
  t.id = id;
  t.first = first;
  t.last = last;
  t.position = [=](int64_t frame) { return g(arc_at(profile, static_cast<double>(frame - first) / kFps)); };
  return t;
}

int64_t frames_of(const std::vector<Piece>& profile) {
  return static_cast<int64_t>(std::llround(profile_seconds(profile) * kFps));
}

// Frames [start, end] of the tracks as one real segment (reversible zfp, decoded by rigstream).
Segment make_segment(const std::vector<Track>& tracks, int64_t start, int64_t end, double fps = kFps) {
  rigstream::tools::RawSegment raw;
  raw.startFrame = start;
  raw.endFrame = end;
  raw.fps = fps;
  for (const Track& t : tracks) {
    const int64_t a = std::max(start, t.first), b = std::min(end, t.last);
    if (a > b) continue;
    rigstream::tools::RawRig rig;
    rig.id = t.id;
    rig.type = t.type;
    rig.has_range = true;
    rig.startFrame = a;
    rig.endFrame = b;
    for (int64_t f = a;; ++f) {  // not `f <= b`: b may be INT64_MAX
      const auto p = t.position(f);
      rig.loc.insert(rig.loc.end(), {static_cast<float>(p.first), 1.0f, static_cast<float>(p.second)});
      if (f == b) break;
    }
    raw.rigs.push_back(std::move(rig));
  }
  rigstream::tools::ZfpSettings settings;
  settings.mode = rigstream::tools::ZfpMode::reversible;
  const std::string json = rigstream::tools::encode_segment(raw, settings);
  auto decoded = rigstream::decode_segment(reinterpret_cast<const uint8_t*>(json.data()), json.size());
  REQUIRE(decoded.ok());
  return decoded.take();
}

// Feeds frames [start, end] in segments whose lengths cycle through `lengths`.
MotionMetrics feed(const std::vector<Track>& tracks, int64_t start, int64_t end,
                   const std::vector<int64_t>& lengths = {30}, const MetricsOptions& options = {}) {
  MotionMetrics metrics(options);
  size_t k = 0;
  for (int64_t a = start; a <= end; k = (k + 1) % lengths.size()) {
    const int64_t b = std::min(end, a + lengths[k] - 1);
    REQUIRE(metrics.add(make_segment(tracks, a, b)).code == rigstream::ErrorCode::ok);
    a = b + 1;
  }
  return metrics;
}

const RigMetrics& rig_of(const MotionMetrics& m, const std::string& id) {
  const long index = m.find_rig(id);
  REQUIRE(index >= 0);
  return m.rig(static_cast<size_t>(index));
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// Every figure of two metrics, bit for bit.
void require_identical(const MotionMetrics& a, const MotionMetrics& b) {
  REQUIRE(a.frames() == b.frames());
  REQUIRE(a.current_frame() == b.current_frame());
  REQUIRE(a.rig_count() == b.rig_count());
  // Rigs and teams are listed in order of first appearance, which depends on the segmentation:
  // compare them by id.
  for (size_t i = 0; i < a.rig_count(); ++i) {
    const RigMetrics& x = a.rig(i);
    const long other = b.find_rig(x.id);
    REQUIRE(other >= 0);
    const RigMetrics& y = b.rig(static_cast<size_t>(other));
    INFO("rig " << x.id);
    for (auto pair : {std::make_pair(x.distance, y.distance), std::make_pair(x.speed, y.speed),
                      std::make_pair(x.top_speed, y.top_speed), std::make_pair(x.acceleration, y.acceleration),
                      std::make_pair(x.x, y.x), std::make_pair(x.z, y.z),
                      std::make_pair(x.nearest_distance, y.nearest_distance),
                      std::make_pair(x.possession_seconds, y.possession_seconds)})
      REQUIRE(same_bits(pair.first, pair.second));
    for (int band = 0; band < rigstream::kSpeedBandCount; ++band) {
      REQUIRE(same_bits(x.band_distance[band], y.band_distance[band]));
      REQUIRE(same_bits(x.band_seconds[band], y.band_seconds[band]));
    }
    REQUIRE(x.sprints == y.sprints);
    REQUIRE(x.accelerations == y.accelerations);
    REQUIRE(x.decelerations == y.decelerations);
    REQUIRE(x.frames == y.frames);
    REQUIRE(x.glitches == y.glitches);
    REQUIRE(x.tracks == y.tracks);
    REQUIRE(x.last_frame == y.last_frame);
    REQUIRE((x.nearest_rig < 0) == (y.nearest_rig < 0));
    if (x.nearest_rig >= 0)
      REQUIRE(a.rig(static_cast<size_t>(x.nearest_rig)).id == b.rig(static_cast<size_t>(y.nearest_rig)).id);
    const auto ha = a.heatmap(i), hb = b.heatmap(static_cast<size_t>(other));
    REQUIRE(ha.nx == hb.nx);
    REQUIRE(ha.nz == hb.nz);
    REQUIRE(same_bits(ha.min_x, hb.min_x));
    REQUIRE(same_bits(ha.min_z, hb.min_z));
    for (uint32_t j = 0; j < ha.nz; ++j)
      for (uint32_t c = 0; c < ha.nx; ++c) REQUIRE(ha.at(c, j) == hb.at(c, j));
  }
  REQUIRE(a.team_count() == b.team_count());
  for (size_t i = 0; i < a.team_count(); ++i) {
    const TeamMetrics& x = a.team(i);
    size_t k = 0;
    while (k < b.team_count() && b.team(k).id != x.id) ++k;
    REQUIRE(k < b.team_count());
    const TeamMetrics& y = b.team(k);
    REQUIRE(x.players == y.players);
    REQUIRE(x.frames == y.frames);
    for (auto pair : {std::make_pair(x.centroid[0], y.centroid[0]), std::make_pair(x.centroid[1], y.centroid[1]),
                      std::make_pair(x.width, y.width), std::make_pair(x.depth, y.depth),
                      std::make_pair(x.mean_distance, y.mean_distance),
                      std::make_pair(x.average_width, y.average_width),
                      std::make_pair(x.average_depth, y.average_depth),
                      std::make_pair(x.average_mean_distance, y.average_mean_distance)})
      REQUIRE(same_bits(pair.first, pair.second));
  }
}

void require_within(double actual, double expected, double relative) {
  INFO("actual " << actual << ", expected " << expected);
  REQUIRE(std::fabs(actual - expected) <= relative * std::fabs(expected));
}

// Walking 1.5 m/s between sprints at 8 m/s of 3 s, 0.8 s (too short) and 2 s.
std::vector<Piece> sprint_profile() {
  return {{10, 1.5, 1.5}, {3, 8, 8}, {8, 1.5, 1.5}, {0.8, 8, 8}, {8, 1.5, 1.5}, {2, 8, 8}, {6, 1.5, 1.5}};
}

}  // namespace

TEST_CASE("metrics: a straight line at constant speed", "[metrics]") {
  const std::vector<Piece> profile = {{20, 5, 5}};
  const auto m = feed({moving("home-1", 0, frames_of(profile), line(-30, 10, 0.3), profile)}, 0,
                      frames_of(profile));
  const RigMetrics& r = rig_of(m, "home-1");
  require_within(r.distance, arc_at(profile, 20), 0.01);
  require_within(r.top_speed, 5, 0.03);
  require_within(r.band_distance[rigstream::kRun], r.distance, 1e-12);  // 4 <= 5 < 7
  require_within(r.band_seconds[rigstream::kRun], 20, 1e-9);
  REQUIRE(r.sprints == 0);
  REQUIRE(r.accelerations == 0);
  REQUIRE(r.decelerations == 0);
  REQUIRE(r.team == "home");
  REQUIRE(r.tracks == 1);
}

TEST_CASE("metrics: a circle", "[metrics]") {
  const std::vector<Piece> profile = {{30, 6, 6}};
  const auto m = feed({moving("away-3", 0, frames_of(profile), circle(12), profile)}, 0, frames_of(profile));
  const RigMetrics& r = rig_of(m, "away-3");
  require_within(r.distance, 180, 0.01);
  require_within(r.top_speed, 6, 0.03);
  REQUIRE(r.sprints == 0);
}

TEST_CASE("metrics: sprints of known duration between walking", "[metrics]") {
  const auto profile = sprint_profile();
  const int64_t last = frames_of(profile);
  const auto m = feed({moving("home-9", 0, last, line(0, 0, 0), profile)}, 0, last);
  const RigMetrics& r = rig_of(m, "home-9");
  require_within(r.distance, arc_at(profile, profile_seconds(profile)), 0.01);
  require_within(r.top_speed, top_of(profile), 0.03);
  REQUIRE(r.sprints == 2);  // the 0.8 s burst is not held for 1 s
  REQUIRE(r.band_distance[rigstream::kSprint] > 0.9 * 8 * 5.8 - 8);
  double bands = 0;
  for (double d : r.band_distance) bands += d;
  require_within(bands, r.distance, 1e-12);
}

TEST_CASE("metrics: accelerations and decelerations above 3 m/s^2 for 0.5 s", "[metrics]") {
  // 0 -> 8 m/s at 4 m/s^2, hold, 8 -> 0 at 4 m/s^2; then the same at 2 m/s^2 (below threshold).
  const std::vector<Piece> profile = {{1, 0, 0},  {2, 0, 8}, {3, 8, 8}, {2, 8, 0}, {2, 0, 0},
                                      {4, 0, 8},  {3, 8, 8}, {4, 8, 0}, {1, 0, 0}};
  const int64_t last = frames_of(profile);
  const auto m = feed({moving("home-2", 0, last, line(5, 5, 1), profile)}, 0, last);
  const RigMetrics& r = rig_of(m, "home-2");
  REQUIRE(r.accelerations == 1);
  REQUIRE(r.decelerations == 1);
  REQUIRE(r.sprints == 2);
  require_within(r.distance, arc_at(profile, profile_seconds(profile)), 0.01);
  require_within(r.top_speed, 8, 0.03);
}

TEST_CASE("metrics: a shuttle run with turns", "[metrics]") {
  const std::vector<Piece> profile = {{1, 0, 6}, {32, 6, 6}, {1, 6, 0}};
  const int64_t last = frames_of(profile);
  const auto m = feed({moving("home-4", 0, last, shuttle(20), profile)}, 0, last, {45, 15, 30});
  const RigMetrics& r = rig_of(m, "home-4");
  require_within(r.distance, arc_at(profile, profile_seconds(profile)), 0.01);
  require_within(r.top_speed, 6, 0.03);
  REQUIRE(r.sprints == 0);
}

TEST_CASE("metrics: a rig that leaves and rejoins gets no distance across the gap", "[metrics]") {
  const std::vector<Piece> a = {{10, 3, 3}}, b = {{10, 4, 4}};
  Track first = moving("home-5", 0, 300, line(0, 0, 0), a);
  Track second = moving("home-5", 450, 750, line(40, 30, 0.5), b);  // 40+ m away after 5 s
  Track both;
  both.id = "home-5";
  both.first = 0;
  both.last = 750;
  both.position = [&](int64_t f) { return f <= 300 ? first.position(f) : second.position(f); };
  Track other = moving("away-1", 0, 750, line(0, -10, 0), {{30, 1, 1}});
  // The rig is absent from frames 301..449; segments of 30, the 11th one missing altogether.
  MotionMetrics m;
  for (int64_t start = 0; start <= 750; start += 30) {
    if (start == 330) continue;  // a missing segment
    std::vector<Track> tracks = {other};
    if (start <= 300 || start + 29 >= 450) {
      Track t = both;
      if (start <= 300) t.last = 300;
      else t.first = 450;
      tracks.push_back(t);
    }
    REQUIRE(m.add(make_segment(tracks, start, std::min<int64_t>(750, start + 29))).code == rigstream::ErrorCode::ok);
  }
  const RigMetrics& r = rig_of(m, "home-5");
  require_within(r.distance, 30 + 40, 0.01);
  REQUIRE(r.tracks == 2);
  require_within(r.top_speed, 4, 0.03);
  const RigMetrics& o = rig_of(m, "away-1");
  REQUIRE(o.tracks == 2);  // the missing segment is a gap for it too
  require_within(o.distance, 25 - 1, 0.01);
  REQUIRE(m.frames() == 751 - 30);
}

TEST_CASE("metrics: a glitch frame 50 m away is skipped; a lasting jump restarts the track", "[metrics]") {
  const std::vector<Piece> profile = {{10, 5, 5}};
  Track t = moving("home-6", 0, 300, line(0, 0, 0), profile);
  const auto base = t.position;
  t.position = [=](int64_t f) {
    auto p = base(f);
    if (f == 100) p.second += 50;   // one frame 50 m off
    if (f >= 200) p.first += 60;    // teleported for good
    return p;
  };
  const auto m = feed({t}, 0, 300);
  const RigMetrics& r = rig_of(m, "home-6");
  // The first frame of the jump is rejected too (nothing yet tells it from a glitch); the second
  // confirms it and starts a new track: two steps are lost.
  REQUIRE(r.glitches == 2);
  REQUIRE(r.tracks == 2);
  require_within(r.distance, 50 - 2 * 5.0 / kFps, 0.01);
  require_within(r.top_speed, 5, 0.03);
}

TEST_CASE("metrics: incremental equals batch to the last bit", "[metrics]") {
  const auto profile = sprint_profile();
  const int64_t last = frames_of(profile);
  std::vector<Track> tracks = {moving("home-1", 0, last, line(-20, 0, 0.2), profile),
                               moving("home-2", 40, last - 60, circle(15), {{40, 5, 5}}),
                               moving("away-1", 0, last, shuttle(25), {{40, 6.5, 6.5}}),
                               moving("ball", 0, last, circle(20), {{40, 12, 12}})};
  tracks[3].type = "ball";
  const MotionMetrics batch = feed(tracks, 0, last, {last + 1});
  for (const std::vector<int64_t>& lengths :
       {std::vector<int64_t>{1}, {7, 30, 45, 13}, {30}, {2, 150}}) {
    const MotionMetrics parts = feed(tracks, 0, last, lengths);
    require_identical(batch, parts);
  }
  // Overlapping segments: frames already fed are ignored.
  MotionMetrics overlap;
  for (int64_t a = 0; a <= last; a += 20) REQUIRE(overlap.add(make_segment(tracks, a, std::min(last, a + 39))).code == rigstream::ErrorCode::ok);
  require_identical(batch, overlap);
}

TEST_CASE("metrics: team centroid, width, depth and spread against a direct computation", "[metrics]") {
  std::vector<Track> tracks;
  for (int i = 0; i < 5; ++i)
    tracks.push_back(moving("home-" + std::to_string(i + 1), 0, 299, line(-10.0 * i, 3.0 * i, 0.4 * i), {{10, 1.0 + i, 1.0 + i}}));
  for (int i = 0; i < 3; ++i)
    tracks.push_back(moving("away-" + std::to_string(i + 1), 0, 299, circle(5.0 + 4 * i), {{10, 2.0 + i, 2.0 + i}}));
  tracks.push_back(moving("ball", 0, 299, line(-10, 3, 0.4), {{10, 2, 2}}));  // follows home-2 exactly
  tracks.back().type = "ball";
  const auto m = feed(tracks, 0, 299, {60, 17});
  REQUIRE(m.team_count() == 2);
  double avg_width[2] = {0, 0};
  for (int64_t f = 0; f <= 299; ++f) {
    for (int team = 0; team < 2; ++team) {
      double lo = 1e9, hi = -1e9;
      for (size_t r = team == 0 ? 0 : 5; r < (team == 0 ? 5u : 8u); ++r) {
        const double x = static_cast<float>(tracks[r].position(f).first);
        lo = std::min(lo, x), hi = std::max(hi, x);
      }
      avg_width[team] += (hi - lo) / 300;
    }
  }
  for (int team = 0; team < 2; ++team) {
    const TeamMetrics& t = m.team(static_cast<size_t>(team));
    REQUIRE(t.id == (team == 0 ? "home" : "away"));
    const size_t from = team == 0 ? 0 : 5, to = team == 0 ? 5 : 8;
    double sx = 0, sz = 0, x0 = 1e9, x1 = -1e9, z0 = 1e9, z1 = -1e9;
    for (size_t r = from; r < to; ++r) {
      const auto p = tracks[r].position(299);
      const double x = static_cast<float>(p.first), z = static_cast<float>(p.second);
      sx += x, sz += z, x0 = std::min(x0, x), x1 = std::max(x1, x), z0 = std::min(z0, z), z1 = std::max(z1, z);
    }
    const double cx = sx / static_cast<double>(to - from), cz = sz / static_cast<double>(to - from);
    double spread = 0;
    for (size_t r = from; r < to; ++r) {
      const auto p = tracks[r].position(299);
      spread += std::hypot(static_cast<float>(p.first) - cx, static_cast<float>(p.second) - cz);
    }
    REQUIRE(t.players == to - from);
    REQUIRE(t.frames == 300);
    REQUIRE(t.centroid[0] == Approx(cx).epsilon(1e-12));
    REQUIRE(t.centroid[1] == Approx(cz).epsilon(1e-12));
    REQUIRE(t.width == Approx(x1 - x0).epsilon(1e-12));
    REQUIRE(t.depth == Approx(z1 - z0).epsilon(1e-12));
    REQUIRE(t.mean_distance == Approx(spread / static_cast<double>(to - from)).epsilon(1e-12));
    REQUIRE(t.average_width == Approx(avg_width[team]).epsilon(1e-9));
  }
  const RigMetrics& ball = rig_of(m, "ball");
  REQUIRE(ball.is_ball);
  REQUIRE(ball.team.empty());
  REQUIRE(ball.nearest_rig == m.find_rig("home-2"));
  REQUIRE(ball.nearest_distance == 0);
  require_within(rig_of(m, "home-2").possession_seconds, 10, 1e-9);
  require_within(ball.top_speed, 2, 0.03);
}

TEST_CASE("metrics: heatmaps grow in 1 m cells anchored at 0, or keep fixed bounds", "[metrics]") {
  const std::vector<Piece> profile = {{3, 0, 0}, {6, 2, 2}, {2, 0, 0}};
  const int64_t last = frames_of(profile);
  Track t = moving("home-1", 0, last, line(2.5, 3.5, kPi * 0.75), profile);
  for (bool fixed : {false, true}) {
    MetricsOptions options;
    options.heatmap_fixed_bounds = fixed;
    options.heatmap_min_x = -4, options.heatmap_max_x = 2;  // cuts off the start
    options.heatmap_min_z = 0, options.heatmap_max_z = 20;
    const auto m = feed({t}, 0, last, {30}, options);
    const auto view = m.heatmap(0);
    std::vector<std::vector<uint32_t>> expected;  // [j][i] by direct binning
    const double x0 = fixed ? -4 : std::floor(t.position(last).first);
    const double z0 = fixed ? 0 : std::floor(t.position(0).second);
    const uint32_t nx = fixed ? 6 : static_cast<uint32_t>(std::floor(t.position(0).first) - x0 + 1);
    const uint32_t nz = fixed ? 20 : static_cast<uint32_t>(std::floor(t.position(last).second) - z0 + 1);
    expected.assign(nz, std::vector<uint32_t>(nx, 0));
    uint64_t outside = 0;
    for (int64_t f = 0; f <= last; ++f) {
      const double x = static_cast<float>(t.position(f).first), z = static_cast<float>(t.position(f).second);
      const long i = static_cast<long>(std::floor(x - x0)), j = static_cast<long>(std::floor(z - z0));
      if (i < 0 || j < 0 || i >= static_cast<long>(nx) || j >= static_cast<long>(nz)) ++outside;
      else ++expected[static_cast<size_t>(j)][static_cast<size_t>(i)];
    }
    INFO("fixed " << fixed);
    REQUIRE(view.nx == nx);
    REQUIRE(view.nz == nz);
    REQUIRE(view.min_x == x0);
    REQUIRE(view.min_z == z0);
    REQUIRE(view.outside == outside);
    REQUIRE((outside > 0) == fixed);
    for (uint32_t j = 0; j < nz; ++j)
      for (uint32_t i = 0; i < nx; ++i) REQUIRE(view.at(i, j) == expected[j][i]);
  }
}

TEST_CASE("metrics: bad options, another fps and non-finite positions", "[metrics]") {
  const Track t = moving("home-1", 0, 59, line(0, 0, 0), {{2, 3, 3}});
  MetricsOptions bad;
  bad.band_edges[1] = 1;
  MotionMetrics wrong(bad);
  REQUIRE(wrong.add(make_segment({t}, 0, 29)).code == rigstream::ErrorCode::invalid_argument);
  REQUIRE(wrong.frames() == 0);

  MotionMetrics m;
  REQUIRE(m.add(make_segment({t}, 0, 29)).code == rigstream::ErrorCode::ok);
  const auto e = m.add(make_segment({t}, 30, 59, 25));
  REQUIRE(e.code == rigstream::ErrorCode::invalid_argument);
  REQUIRE(e.path == "header.fps");
  REQUIRE(m.frames() == 30);

  // A hand-made segment (decoders never produce NaN from reversible zfp, hostile data may).
  Segment s = make_segment({t}, 30, 59);
  s.arena[s.rigs[0].field(rigstream::Field::loc).offset + 3 * 10] = NAN;
  REQUIRE(m.add(s).code == rigstream::ErrorCode::ok);
  REQUIRE(rig_of(m, "home-1").tracks == 2);  // treated as absent: a gap
  REQUIRE(std::isfinite(rig_of(m, "home-1").distance));
  s.rigs[0].endFrame = 70;  // beyond its loc and the header
  REQUIRE(m.add(s).code == rigstream::ErrorCode::invalid_argument);
  m.reset();
  REQUIRE(m.rig_count() == 0);
  REQUIRE(m.frames() == 0);
}

TEST_CASE("metrics: frames at the ends of the int64 range", "[metrics]") {
  for (const int64_t start : {INT64_MIN, INT64_MAX - 59}) {
    Track t = moving("home-1", start, start + 59, line(0, 0, 0), {{2, 3, 3}});
    t.position = [=](int64_t f) { return std::make_pair(0.1 * static_cast<double>(f - start), 0.0); };
    MotionMetrics m;
    REQUIRE(m.add(make_segment({t}, start, start + 29)).code == rigstream::ErrorCode::ok);
    REQUIRE(m.add(make_segment({t}, start + 30, start + 59)).code == rigstream::ErrorCode::ok);
    REQUIRE(m.current_frame() == start + 59);
    require_within(rig_of(m, "home-1").distance, 5.9, 1e-6);
    require_within(rig_of(m, "home-1").top_speed, 3, 1e-6);
  }
}

// ---------------------------------------------------------------------------------------------
// The CLI `rigstream metrics`.

namespace {

using rigstream_test::CliTempDir;
using rigstream_test::cli_write_file;
using rigstream_test::run_cli;

std::string segment_text(const std::vector<Track>& tracks, int64_t start, int64_t end) {
  rigstream::tools::RawSegment raw;
  raw.startFrame = start;
  raw.endFrame = end;
  for (const Track& t : tracks) {
    rigstream::tools::RawRig rig;
    rig.id = t.id;
    rig.type = t.type;
    for (int64_t f = start; f <= end; ++f) {
      const auto p = t.position(f);
      rig.loc.insert(rig.loc.end(), {static_cast<float>(p.first), 0.0f, static_cast<float>(p.second)});
    }
    raw.rigs.push_back(std::move(rig));
  }
  rigstream::tools::ZfpSettings settings;
  settings.mode = rigstream::tools::ZfpMode::reversible;
  return rigstream::tools::encode_segment(raw, settings);
}

}  // namespace

TEST_CASE("metrics CLI: a folder, a manifest and the files give the same report", "[metrics][cli]") {
  CliTempDir dir;
  const auto profile = sprint_profile();
  const int64_t last = 1199;
  const std::vector<Track> tracks = {moving("home-1", 0, last, line(0, 0, 0), profile),
                                     moving("away-1", 0, last, circle(10), {{40, 3, 3}})};
  std::string manifest = "{\"version\":1,\"segments\":[";
  std::vector<std::string> files;
  // Written out of order, with names that do not sort by frame: the header decides.
  for (int64_t a = 0, k = 0; a <= last; a += 100, ++k) {
    const std::string name = "seg_" + std::to_string((k * 7) % 12) + ".json";
    cli_write_file(dir.file(name), segment_text(tracks, a, a + 99));
    manifest += std::string(k ? "," : "") + "{\"uri\":\"" + name + "\",\"startFrame\":" + std::to_string(a) +
                ",\"endFrame\":" + std::to_string(a + 99) + "}";
    files.push_back(dir.file(name));
  }
  cli_write_file(dir.file("manifest.json"), manifest + "]}");
  const auto folder = run_cli(dir, {"metrics", dir.path()});
  INFO(folder.err);
  REQUIRE(folder.status == 0);
  REQUIRE(folder.err.empty());
  REQUIRE(folder.out.find("{\"fps\":30,\"frames\":1200,\"rigs\":[") == 0);
  REQUIRE(folder.out.find("\"id\":\"home-1\",\"team\":\"home\"") != std::string::npos);
  REQUIRE(folder.out.find("\"sprints\":2,") != std::string::npos);
  REQUIRE(folder.out.find("\"teams\":[") != std::string::npos);
  REQUIRE(run_cli(dir, {"metrics", dir.file("manifest.json")}).out == folder.out);
  std::vector<std::string> args = {"metrics"};
  for (auto it = files.rbegin(); it != files.rend(); ++it) args.push_back(*it);
  REQUIRE(run_cli(dir, args).out == folder.out);

  const auto heat = run_cli(dir, {"metrics", dir.path(), "--heatmap", "away-1", "--cell", "2"});
  REQUIRE(heat.status == 0);
  REQUIRE(heat.out.find("\"heatmap\":{\"rig\":\"away-1\",\"cell\":2,\"min\":[-10,-10],") != std::string::npos);
}

TEST_CASE("metrics CLI: bad input exits 1 with one line naming the file; usage exits 2", "[metrics][cli]") {
  CliTempDir dir;
  const std::vector<Track> tracks = {moving("home-1", 0, 59, line(0, 0, 0), {{2, 3, 3}})};
  cli_write_file(dir.file("a.json"), segment_text(tracks, 0, 29));
  std::string broken = segment_text(tracks, 30, 59);
  broken.replace(broken.find("\"loc\":\"") + 12, 4, "!!!!");
  cli_write_file(dir.file("b.json"), broken);
  const auto bad = run_cli(dir, {"metrics", dir.path()});
  REQUIRE(bad.status == 1);
  REQUIRE(bad.out.empty());
  REQUIRE(bad.err_lines().size() == 1);
  REQUIRE(bad.err.rfind("rigstream: error: " + dir.file("b.json") + ": rigs[0].loc: ", 0) == 0);

  cli_write_file(dir.file("m.json"), "{\"version\":1,\"segments\":[{\"uri\":\"https://x/a.json\",\"startFrame\":0,\"endFrame\":29}]}");
  const auto remote = run_cli(dir, {"metrics", dir.file("m.json")});
  REQUIRE(remote.status == 1);
  REQUIRE(remote.err.rfind("rigstream: error: " + dir.file("m.json") + ": segments[0].uri: ", 0) == 0);
  const auto missing = run_cli(dir, {"metrics", dir.file("nothing.json")});
  REQUIRE(missing.status == 1);
  REQUIRE(missing.err.rfind("rigstream: error: " + dir.file("nothing.json") + ": cannot open", 0) == 0);
  const auto no_rig = run_cli(dir, {"metrics", dir.file("a.json"), "--heatmap", "nobody"});
  REQUIRE(no_rig.status == 1);
  REQUIRE(no_rig.err_lines().size() == 1);

  REQUIRE(run_cli(dir, {"metrics"}).status == 2);
  REQUIRE(run_cli(dir, {"metrics", dir.file("a.json"), "--cell", "0"}).status == 2);
  REQUIRE(run_cli(dir, {"metrics", dir.file("a.json"), "--team", "oops"}).status == 2);
  REQUIRE(run_cli(dir, {"metrics", dir.file("a.json"), "--bogus"}).status == 2);
  const auto help = run_cli(dir, {"metrics", "--help"});
  REQUIRE(help.status == 0);
  REQUIRE(help.out.find("usage: rigstream metrics") == 0);
}
