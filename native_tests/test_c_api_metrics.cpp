// The motion metrics of the C ABI (rs_metrics_* in include/rigstream/rigstream.h): NULL handles,
// options, errors, and JSON equal to rigstream::metrics_json of the C++ API fed the same
// segments; and the number writer of metrics_json against std::to_chars.
#include <catch2/catch.hpp>

#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "encoder.h"
#include "rigstream/metrics.h"
#include "rigstream/rigstream.h"
#include "rigstream/segment.h"

namespace {

using rigstream::tools::RawRig;
using rigstream::tools::RawSegment;

// Two players of team "home" and a ball moving on known lines, frames [start, end] at 30 fps.
std::string moving_segment(int64_t start, int64_t end, double fps = 30) {
  RawSegment raw;
  raw.startFrame = start;
  raw.endFrame = end;
  raw.fps = fps;
  const char* ids[] = {"home-1", "home-2", "ball"};
  for (int r = 0; r < 3; ++r) {
    RawRig rig;
    rig.id = ids[r];
    rig.type = r == 2 ? "ball" : "humanoid";
    for (int64_t f = start; f <= end; ++f) {
      const double t = static_cast<double>(f) / 30.0;
      rig.loc.insert(rig.loc.end(), {static_cast<float>(t * (1.5 + 2 * r)), 0.0f, static_cast<float>(r * 3 + std::sin(t))});
    }
    raw.rigs.push_back(std::move(rig));
  }
  rigstream::tools::ZfpSettings settings;
  settings.mode = rigstream::tools::ZfpMode::reversible;
  return rigstream::tools::encode_segment(raw, settings);
}

struct Handles {
  rs_decoder* decoder = rs_decoder_create();
  rs_metrics* metrics = rs_metrics_create();
  std::vector<rs_segment*> segments;
  ~Handles() {
    for (rs_segment* s : segments) rs_segment_free(s);
    rs_metrics_destroy(metrics);
    rs_decoder_destroy(decoder);
  }
  rs_segment* decode(const std::string& text) {
    rs_segment* out = nullptr;
    REQUIRE(rs_decode(decoder, reinterpret_cast<const uint8_t*>(text.data()), text.size(), &out) == RS_OK);
    segments.push_back(out);
    return out;
  }
};

std::string json_of(rs_metrics* metrics, const char* rig = nullptr) {
  size_t length = 12345;
  const char* text = rs_metrics_json(metrics, rig, rig ? std::strlen(rig) : 0, &length);
  REQUIRE(text != nullptr);
  REQUIRE(text[length] == '\0');
  return std::string(text, length);
}

std::string message_of(const rs_metrics* metrics) {
  size_t length = 0;
  const char* text = rs_metrics_last_error_message(metrics, &length);
  return std::string(text, length);
}

}  // namespace

TEST_CASE("c_api metrics: NULL handles are refused, never dereferenced", "[c_api][metrics]") {
  rs_metrics_destroy(nullptr);
  rs_metrics_reset(nullptr);
  CHECK(rs_metrics_set_option(nullptr, RS_METRICS_SMOOTHING_SECONDS, 1) == RS_INVALID_ARGUMENT);
  CHECK(rs_metrics_add(nullptr, nullptr) == RS_INVALID_ARGUMENT);
  size_t length = 99;
  CHECK(rs_metrics_json(nullptr, nullptr, 0, &length) == nullptr);
  CHECK(length == 0);
  CHECK(rs_metrics_last_error_code(nullptr) == RS_INVALID_ARGUMENT);
  CHECK(std::string(rs_metrics_last_error_path(nullptr, &length)).empty());
  CHECK(std::string(rs_metrics_last_error_message(nullptr, nullptr)).empty());
  Handles h;
  REQUIRE(h.metrics != nullptr);
  CHECK(rs_metrics_add(h.metrics, nullptr) == RS_INVALID_ARGUMENT);
  CHECK(rs_metrics_last_error_code(h.metrics) == RS_INVALID_ARGUMENT);
  CHECK(rs_metrics_json(h.metrics, nullptr, 3, &length) == nullptr);
  CHECK(rs_metrics_last_error_code(h.metrics) == RS_INVALID_ARGUMENT);
  CHECK(json_of(h.metrics) == rigstream::metrics_json(rigstream::MotionMetrics()));
  CHECK(rs_metrics_last_error_code(h.metrics) == RS_OK);
}

TEST_CASE("c_api metrics: bad options are refused and leave the option unchanged", "[c_api][metrics]") {
  Handles h;
  CHECK(rs_metrics_set_option(h.metrics, -1, 1) == RS_INVALID_ARGUMENT);
  CHECK(rs_metrics_set_option(h.metrics, RS_METRICS_HEATMAP_CELL + 1, 1) == RS_INVALID_ARGUMENT);
  CHECK(message_of(h.metrics).find("unknown metrics option") != std::string::npos);
  CHECK(rs_metrics_set_option(h.metrics, RS_METRICS_SMOOTHING_SECONDS, std::nan("")) == RS_INVALID_ARGUMENT);
  CHECK(rs_metrics_set_option(h.metrics, RS_METRICS_JOG_SPEED, INFINITY) == RS_INVALID_ARGUMENT);
  // Inconsistent as a whole (jog above run): accepted here, refused by the first add.
  CHECK(rs_metrics_set_option(h.metrics, RS_METRICS_JOG_SPEED, 5) == RS_OK);
  const std::string first_text = moving_segment(0, 29);
  rs_segment* first = h.decode(first_text);
  CHECK(rs_metrics_add(h.metrics, first) == RS_INVALID_ARGUMENT);
  CHECK(message_of(h.metrics).find("band_edges") != std::string::npos);
  // In order again, then the figures equal the C++ API's with the same options.
  CHECK(rs_metrics_set_option(h.metrics, RS_METRICS_RUN_SPEED, 6) == RS_OK);
  CHECK(rs_metrics_set_option(h.metrics, RS_METRICS_HEATMAP_CELL, 0.5) == RS_OK);
  REQUIRE(rs_metrics_add(h.metrics, first) == RS_OK);
  CHECK(rs_metrics_set_option(h.metrics, RS_METRICS_SMOOTHING_SECONDS, 1) == RS_INVALID_ARGUMENT);
  CHECK(message_of(h.metrics).find("before the first segment") != std::string::npos);
  rigstream::MetricsOptions options;
  options.band_edges[0] = 5;
  options.band_edges[1] = 6;
  options.heatmap_cell = 0.5;
  rigstream::MotionMetrics expected(options);
  auto decoded = rigstream::SegmentDecoder().decode(reinterpret_cast<const uint8_t*>(first_text.data()), first_text.size());
  REQUIRE(decoded.ok());
  REQUIRE(expected.add(decoded.value()).code == rigstream::ErrorCode::ok);
  CHECK(json_of(h.metrics, "home-2") == rigstream::metrics_json(expected, {expected.find_rig("home-2")}));
  rs_metrics_reset(h.metrics);  // options may change again
  CHECK(rs_metrics_set_option(h.metrics, RS_METRICS_SMOOTHING_SECONDS, 1) == RS_OK);
}

TEST_CASE("c_api metrics: JSON equals metrics_json after every segment; errors change nothing", "[c_api][metrics]") {
  Handles h;
  rigstream::MotionMetrics expected;
  rigstream::SegmentDecoder decoder;
  for (int64_t start = 0; start < 150; start += 30) {
    const std::string text = moving_segment(start, start + 29);
    rs_segment* segment = h.decode(text);
    REQUIRE(rs_metrics_add(h.metrics, segment) == RS_OK);
    auto decoded = decoder.decode(reinterpret_cast<const uint8_t*>(text.data()), text.size());
    REQUIRE(decoded.ok());
    REQUIRE(expected.add(decoded.value()).code == rigstream::ErrorCode::ok);
    CHECK(json_of(h.metrics) == rigstream::metrics_json(expected));
    CHECK(json_of(h.metrics, "ball") == rigstream::metrics_json(expected, {expected.find_rig("ball")}));
  }
  const std::string before = json_of(h.metrics);
  // A segment entirely before the frames fed: out of order (or twice).
  CHECK(rs_metrics_add(h.metrics, h.segments[1]) == RS_BAD_FRAME_RANGE);
  CHECK(message_of(h.metrics).find("already fed") != std::string::npos);
  // Another fps.
  CHECK(rs_metrics_add(h.metrics, h.decode(moving_segment(150, 179, 25))) == RS_INVALID_ARGUMENT);
  // A rig never fed.
  size_t length = 7;
  CHECK(rs_metrics_json(h.metrics, "nobody", 6, &length) == nullptr);
  CHECK(length == 0);
  CHECK(rs_metrics_last_error_code(h.metrics) == RS_BAD_VALUE);
  CHECK(std::string(rs_metrics_last_error_path(h.metrics, nullptr)) == "heatmap");
  CHECK(json_of(h.metrics) == before);
  rs_metrics_reset(h.metrics);
  CHECK(json_of(h.metrics) == rigstream::metrics_json(rigstream::MotionMetrics()));
  REQUIRE(rs_metrics_add(h.metrics, h.segments[1]) == RS_OK);  // after reset, any frames again
}

TEST_CASE("metrics_json numbers are std::to_chars' shortest form", "[metrics]") {
  std::mt19937_64 rng(11);
  std::vector<double> values = {0.0, -0.0, 1, 30, 100000, 123456, 1e21, 1e22, 1e-7, 0.0001, 0.001,
                                5.966666666666667, 0.1 + 0.2, 1.0 / 3, -2.5e-300,
                                std::numeric_limits<double>::denorm_min(),
                                std::numeric_limits<double>::max(), 9007199254740993.0};
  std::uniform_real_distribution<double> unit(0, 1);
  for (int i = 0; i < 20000; ++i) {
    uint64_t bits = rng();
    double random_bits;
    std::memcpy(&random_bits, &bits, sizeof bits);
    if (std::isfinite(random_bits)) values.push_back(random_bits);
    values.push_back(unit(rng) * std::pow(10.0, static_cast<int>(rng() % 40) - 20));
    values.push_back(std::round(unit(rng) * 1e6));  // counts and whole seconds
    // Short decimals (2.5, 0.0375, 123.456): the shortest form has far fewer than 15 digits.
    values.push_back(static_cast<double>(rng() % 1000000) / std::pow(10.0, static_cast<int>(rng() % 12)));
    values.push_back(std::nextafter(values.back(), 1e300));  // and their neighbours, 16-17 digits
  }
  for (double v : values) {
    char expected[64];
    const auto end = std::to_chars(expected, expected + sizeof expected, v).ptr;
    std::string got;
    rigstream::append_json_number(got, v);
    INFO(std::string(expected, end));
    REQUIRE(got == std::string(expected, end));
  }
  std::string special;
  rigstream::append_json_number(special, std::nan(""));
  rigstream::append_json_number(special, -INFINITY);
  CHECK(special == "\"NaN\"\"-Infinity\"");
}

TEST_CASE("c_api metrics: teams, ball type and fixed heatmap bounds equal the C++ options", "[c_api][metrics]") {
  Handles h;
  CHECK(rs_metrics_set_team(nullptr, "a", 1, "b", 1) == RS_INVALID_ARGUMENT);
  CHECK(rs_metrics_set_team(h.metrics, "", 0, "away", 4) == RS_INVALID_ARGUMENT);
  CHECK(message_of(h.metrics).find("rig id is empty") != std::string::npos);
  CHECK(rs_metrics_set_team(h.metrics, nullptr, 3, "away", 4) == RS_INVALID_ARGUMENT);
  const std::string long_name(257, 'x');
  CHECK(rs_metrics_set_team(h.metrics, "home-1", 6, long_name.data(), long_name.size()) == RS_INVALID_ARGUMENT);
  CHECK(rs_metrics_set_ball_type(h.metrics, "", 0) == RS_INVALID_ARGUMENT);
  CHECK(rs_metrics_set_heatmap_bounds(h.metrics, 1, 0, 0, INFINITY, 5) == RS_INVALID_ARGUMENT);
  // Setting a rig twice replaces its entry; the last word wins.
  REQUIRE(rs_metrics_set_team(h.metrics, "home-2", 6, "home", 4) == RS_OK);
  REQUIRE(rs_metrics_set_team(h.metrics, "home-2", 6, "away", 4) == RS_OK);
  REQUIRE(rs_metrics_set_ball_type(h.metrics, "humanoid", 8) == RS_OK);  // the players become balls
  REQUIRE(rs_metrics_set_ball_type(h.metrics, "ball", 4) == RS_OK);      // and back
  REQUIRE(rs_metrics_set_heatmap_bounds(h.metrics, 1, -1, -2, 6, 9) == RS_OK);
  const std::string text = moving_segment(0, 59);
  REQUIRE(rs_metrics_add(h.metrics, h.decode(text)) == RS_OK);
  CHECK(rs_metrics_set_team(h.metrics, "home-1", 6, "x", 1) == RS_INVALID_ARGUMENT);
  CHECK(message_of(h.metrics).find("before the first segment") != std::string::npos);

  rigstream::MetricsOptions options;
  options.teams = {{"home-2", "away"}};
  options.heatmap_fixed_bounds = true;
  options.heatmap_min_x = -1, options.heatmap_min_z = -2, options.heatmap_max_x = 6, options.heatmap_max_z = 9;
  rigstream::MotionMetrics expected(options);
  auto decoded = rigstream::SegmentDecoder().decode(reinterpret_cast<const uint8_t*>(text.data()), text.size());
  REQUIRE(decoded.ok());
  REQUIRE(expected.add(decoded.value()).code == rigstream::ErrorCode::ok);
  const std::string got = json_of(h.metrics, "home-1");
  CHECK(got == rigstream::metrics_json(expected, {expected.find_rig("home-1")}));
  CHECK(got.find("\"id\":\"away\"") != std::string::npos);
  CHECK(expected.heatmap(expected.find_rig("home-2")).outside > 0);  // home-2 runs past x = 6

  // Back to the default bounds after a reset.
  rs_metrics_reset(h.metrics);
  REQUIRE(rs_metrics_set_heatmap_bounds(h.metrics, 0, 0, 0, 0, 0) == RS_OK);
  REQUIRE(rs_metrics_add(h.metrics, h.segments.back()) == RS_OK);
  options.heatmap_fixed_bounds = false;
  rigstream::MotionMetrics unbounded(options);
  REQUIRE(unbounded.add(decoded.value()).code == rigstream::ErrorCode::ok);
  CHECK(json_of(h.metrics, "home-1") == rigstream::metrics_json(unbounded, {unbounded.find_rig("home-1")}));
}

TEST_CASE("c_api metrics: the speed trace of one add equals the speed after each frame fed alone", "[c_api][metrics]") {
  Handles h;
  double first = -1;
  size_t count = 99;
  CHECK(rs_metrics_speed_trace(h.metrics, "home-1", 6, &first, &count) == nullptr);  // nothing fed
  CHECK(count == 0);
  CHECK(rs_metrics_speed_trace(nullptr, "home-1", 6, &first, &count) == nullptr);
  CHECK(rs_metrics_speed_trace(h.metrics, nullptr, 3, &first, &count) == nullptr);
  CHECK(rs_metrics_speed_trace(h.metrics, "home-1", 6, nullptr, &count) == nullptr);
  REQUIRE(rs_metrics_add(h.metrics, h.decode(moving_segment(0, 29))) == RS_OK);
  REQUIRE(rs_metrics_add(h.metrics, h.decode(moving_segment(30, 89))) == RS_OK);
  CHECK(rs_metrics_speed_trace(h.metrics, "nobody", 6, &first, &count) == nullptr);

  // The same frames fed one at a time: the speed after frame f is the trace's value at f.
  rigstream::MotionMetrics single;
  rigstream::SegmentDecoder decoder;
  for (const char* id : {"home-1", "home-2", "ball"}) {
    const double* trace = rs_metrics_speed_trace(h.metrics, id, std::strlen(id), &first, &count);
    REQUIRE(trace != nullptr);
    CHECK(first == 30);
    CHECK(count == 60);
  }
  for (int64_t f = 0; f < 90; ++f) {
    const std::string text = moving_segment(f, f);
    auto decoded = decoder.decode(reinterpret_cast<const uint8_t*>(text.data()), text.size());
    REQUIRE(decoded.ok());
    REQUIRE(single.add(decoded.value()).code == rigstream::ErrorCode::ok);
    if (f < 30) continue;
    for (const char* id : {"home-1", "home-2", "ball"}) {
      const double* trace = rs_metrics_speed_trace(h.metrics, id, std::strlen(id), &first, &count);
      CHECK(trace[f - 30] == single.rig(static_cast<size_t>(single.find_rig(id))).speed);
    }
  }
  // A track's first sample has no speed yet: NaN, not 0.
  rs_metrics_reset(h.metrics);
  REQUIRE(rs_metrics_add(h.metrics, h.segments.front()) == RS_OK);
  const double* trace = rs_metrics_speed_trace(h.metrics, "home-1", 6, &first, &count);
  REQUIRE(trace != nullptr);
  CHECK(std::isnan(trace[0]));
  CHECK(trace[1] > 0);
  CHECK(first == 0);
}

TEST_CASE("c_api metrics: figures as numbers equal the C++ figures, names as strings", "[c_api][metrics]") {
  Handles h;
  CHECK(rs_metrics_rig_figures(nullptr, nullptr, 0) == 0);
  CHECK(rs_metrics_rig_figures(h.metrics, nullptr, 0) == 0);
  CHECK(std::string(rs_metrics_name(h.metrics, 0, 0, nullptr)).empty());
  const std::string text = moving_segment(0, 44);
  REQUIRE(rs_metrics_add(h.metrics, h.decode(text)) == RS_OK);
  rigstream::MotionMetrics expected;
  auto decoded = rigstream::SegmentDecoder().decode(reinterpret_cast<const uint8_t*>(text.data()), text.size());
  REQUIRE(decoded.ok());
  REQUIRE(expected.add(decoded.value()).code == rigstream::ErrorCode::ok);

  const size_t rigs = rs_metrics_rig_figures(h.metrics, nullptr, 0);
  REQUIRE(rigs == 3);
  std::vector<double> table(rigs * RS_METRICS_RIG_FIGURE_COUNT + 5, -123);
  CHECK(rs_metrics_rig_figures(h.metrics, table.data(), RS_METRICS_RIG_FIGURE_COUNT + 1) == 3);  // one row fits
  CHECK(table[RS_METRICS_RIG_FIGURE_COUNT] == -123);  // nothing written past it
  CHECK(rs_metrics_rig_figures(h.metrics, table.data(), table.size()) == 3);
  for (size_t i = 0; i < rigs; ++i) {
    const rigstream::RigMetrics& r = expected.rig(i);
    const double* row = table.data() + i * RS_METRICS_RIG_FIGURE_COUNT;
    size_t length = 0;
    CHECK(std::string(rs_metrics_name(h.metrics, i, 0, &length)) == r.id);
    CHECK(length == r.id.size());
    CHECK(std::string(rs_metrics_name(h.metrics, i, 1, nullptr)) == r.type);
    CHECK(std::string(rs_metrics_name(h.metrics, i, 2, nullptr)) == r.team);
    CHECK(row[0] == r.distance);
    CHECK(row[1] == r.speed);
    CHECK(row[2] == r.top_speed);
    CHECK(row[7] == r.band_distance[3]);
    CHECK(row[12] == static_cast<double>(r.last_frame));
    CHECK(row[16] == static_cast<double>(r.nearest_rig));
  }
  CHECK(std::string(rs_metrics_name(h.metrics, 3, 0, nullptr)).empty());
  CHECK(std::string(rs_metrics_name(h.metrics, 0, 4, nullptr)).empty());
  // The heatmap as counts: the view of the C++ API, geometry included.
  double geometry[8];
  CHECK(rs_metrics_heatmap(h.metrics, "nobody", 6, geometry) == nullptr);
  CHECK(geometry[3] == 0);
  CHECK(rs_metrics_heatmap(h.metrics, "ball", 4, nullptr) == nullptr);
  const uint32_t* counts = rs_metrics_heatmap(h.metrics, "home-2", 6, geometry);
  REQUIRE(counts != nullptr);
  const rigstream::HeatmapView want = expected.heatmap(static_cast<size_t>(expected.find_rig("home-2")));
  CHECK(geometry[0] == want.cell);
  CHECK((geometry[1] == want.min_x && geometry[2] == want.min_z));
  CHECK((geometry[3] == want.nx && geometry[4] == want.nz && geometry[5] == static_cast<double>(want.stride)));
  CHECK(geometry[7] == 30);
  uint64_t total = 0;
  for (uint32_t j = 0; j < want.nz; ++j)
    for (uint32_t i = 0; i < want.nx; ++i) {
      CHECK(counts[j * want.stride + i] == want.at(i, j));
      total += counts[j * want.stride + i];
    }
  CHECK(total == expected.rig(static_cast<size_t>(expected.find_rig("home-2"))).frames);
  REQUIRE(rs_metrics_team_figures(h.metrics, nullptr, 0) == 1);
  std::vector<double> teams(RS_METRICS_TEAM_FIGURE_COUNT);
  CHECK(rs_metrics_team_figures(h.metrics, teams.data(), teams.size()) == 1);
  CHECK(std::string(rs_metrics_name(h.metrics, 0, 3, nullptr)) == "home");
  CHECK(teams[1] == expected.team(0).centroid[0]);
  CHECK(teams[3] == expected.team(0).width);
  CHECK(teams[8] == expected.team(0).average_mean_distance);
}
