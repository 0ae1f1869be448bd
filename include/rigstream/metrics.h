// rigstream/metrics.h — motion metrics for live-game dashboards, computed incrementally from
// decoded segments (docs/metrics.md explains every figure, its defaults and its filters).
//
// Segments are fed in frame order as they arrive; after every add() the figures describe the
// frames fed so far and are bit-identical to feeding the same frames in one segment or in many
// (every figure at frame F depends only on frames <= F, computed frame by frame in the same order
// whatever the segmentation). The metrics read each Segment's arena in place (no copy of the
// positions), so a C ABI can wrap a MotionMetrics next to the decoded segments it already holds.
//
// Everything is on the ground plane: x and z of each rig's `loc` (y is up, metres).
// No exceptions; memory is allocated when a rig is first seen, when a heatmap grows and when a
// segment holds more rig-frames than any before (the speed trace), never per frame otherwise.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "rigstream/error.h"
#include "rigstream/segment.h"

namespace rigstream {

// Speed bands, by smoothed speed: walk < band_edges[0] <= jog < [1] <= run < [2] <= sprint.
enum SpeedBand : int { kWalk = 0, kJog = 1, kRun = 2, kSprint = 3 };
constexpr int kSpeedBandCount = 4;
const char* speed_band_name(int band) noexcept;  // "walk", "jog", "run", "sprint"; "" otherwise

struct MetricsOptions {
  // Speed is the trailing moving average of the finite-difference velocity over the last
  // N = max(1, round(smoothing_seconds * fps)) frames, which is the displacement over that window
  // divided by its duration (docs/metrics.md, "Speed").
  double smoothing_seconds = 0.5;
  double band_edges[kSpeedBandCount - 1] = {2.0, 4.0, 7.0};  // m/s
  double sprint_speed = 7.0;           // m/s: a sprint is speed >= this ...
  double sprint_min_seconds = 1.0;     // ... held at least this long
  double accel_threshold = 3.0;        // m/s^2: an acceleration (deceleration) is a > (a < -) this ...
  double accel_min_seconds = 0.5;      // ... held at least this long
  double max_person_speed = 12.0;      // m/s: a faster step of a person is a glitch, not integrated
  double max_ball_speed = 45.0;        // m/s: the same for balls
  double possession_radius = 2.0;      // m: the nearest player within this counts as possessing
  std::string ball_type = "ball";      // rigs of this type are balls (and in no team)
  // Team of a rig id: an explicit entry here wins; otherwise the id's prefix before its last '-'
  // ("home-7" -> "home"); an id without '-' (or starting with it) is in no team.
  std::vector<std::pair<std::string, std::string>> teams;
  // Heatmaps: cells of heatmap_cell metres. Default: grow on demand, cells anchored at x = z = 0
  // (cell i covers [i*cell, (i+1)*cell)); fixed_bounds: only [min, max) of x and z is counted.
  bool heatmaps = true;
  double heatmap_cell = 1.0;
  bool heatmap_fixed_bounds = false;
  double heatmap_min_x = 0, heatmap_min_z = 0, heatmap_max_x = 0, heatmap_max_z = 0;
};

// The running figures of one rig (distances in metres, speeds in m/s, times in seconds).
struct RigMetrics {
  std::string id, type, team;  // team "" for balls and rigs in no team
  bool is_ball = false;
  int team_index = -1;         // into MotionMetrics::team(); -1 for none
  double distance = 0;         // integrated ground distance of accepted steps
  double speed = 0;            // smoothed speed at the rig's last accepted frame
  double top_speed = 0;        // highest smoothed speed over at least half a window
  double acceleration = 0;     // m/s^2 at the last accepted frame
  double band_distance[kSpeedBandCount] = {};
  double band_seconds[kSpeedBandCount] = {};
  uint32_t sprints = 0, accelerations = 0, decelerations = 0;
  uint64_t frames = 0;         // accepted samples (heatmap total, in frames)
  uint64_t glitches = 0;       // samples rejected as implausible
  uint64_t tracks = 0;         // continuous tracks; tracks - 1 gaps or jumps restarted it
  int64_t last_frame = 0;      // last accepted frame (valid when frames > 0)
  double x = 0, z = 0;         // position at last_frame
  // Balls only, at the current frame: nearest present player (index into rig(), -1 none) and
  // its ground distance. Players: seconds as the nearest player within possession_radius.
  int64_t nearest_rig = -1;
  double nearest_distance = 0;
  double possession_seconds = 0;
};

// One team's shape at the current frame, and its averages over the frames it was present.
struct TeamMetrics {
  std::string id;
  uint32_t players = 0;           // present at the current frame
  double centroid[2] = {0, 0};    // x, z
  double width = 0, depth = 0;    // max - min of x, of z
  double mean_distance = 0;       // mean ground distance of its players to the centroid
  uint64_t frames = 0;            // frames with at least one player present
  double average_width = 0, average_depth = 0, average_mean_distance = 0;
};

// A heatmap as a view into the metrics' storage: rows along z, `stride` counts per row; the
// cell (i, j) covers x in [min_x + i*cell, ...) and z in [min_z + j*cell, ...) and holds frames.
// The view spans the bounding box of visited cells (fixed bounds: exactly the given bounds).
struct HeatmapView {
  double cell = 0, min_x = 0, min_z = 0;
  uint32_t nx = 0, nz = 0;
  size_t stride = 0;
  const uint32_t* frames = nullptr;  // nx*nz cells at frames[j*stride + i]; null when empty
  uint64_t outside = 0;              // fixed bounds: frames spent outside them
  uint32_t at(uint32_t i, uint32_t j) const { return frames[j * stride + i]; }
};

// The smoothed speed of one rig at every frame of the last add(): speeds[k] is frame
// first_frame + k, NaN where the rig had no accepted sample (absent, a glitch, a frame fed
// before, or the first sample of a track). Empty for a rig not in the last segment.
struct SpeedTraceView {
  int64_t first_frame = 0;
  size_t count = 0;
  const double* speeds = nullptr;
};

class MotionMetrics {
 public:
  explicit MotionMetrics(MetricsOptions options = {});
  ~MotionMetrics();
  MotionMetrics(MotionMetrics&&) noexcept;
  MotionMetrics& operator=(MotionMetrics&&) noexcept;
  MotionMetrics(const MotionMetrics&) = delete;
  MotionMetrics& operator=(const MotionMetrics&) = delete;

  // Adds a decoded segment's frames, in frame order. A rig's frame at or before the last one
  // fed for it is ignored (overlapping segments never count twice); team and ball figures of a
  // frame are computed once, when the frame is first fed. The first segment fixes fps; a
  // segment with another fps, or options that make no sense, give invalid_argument and change
  // nothing.
  Error add(const Segment& segment);

  // Forgets every frame and rig (options stay).
  void reset();

  const MetricsOptions& options() const noexcept;
  double fps() const noexcept;             // 0 before the first segment
  uint64_t frames() const noexcept;        // distinct frames fed
  int64_t current_frame() const noexcept;  // the last frame fed (valid when frames() > 0)
  size_t rig_count() const noexcept;       // rigs in order of first appearance
  const RigMetrics& rig(size_t index) const;  // an empty RigMetrics when index >= rig_count()
  long find_rig(const std::string& id) const;  // index, or -1
  size_t team_count() const noexcept;      // teams in order of first appearance
  const TeamMetrics& team(size_t index) const;  // empty when index >= team_count()
  // Valid until the next add() or reset(); empty for an unknown index or heatmaps off.
  HeatmapView heatmap(size_t rig_index) const;
  // Valid until the next add() or reset(); empty for an unknown index or a rig not in the last
  // segment. Lets a chart show speed per frame without a second speed formula.
  SpeedTraceView speed_trace(size_t rig_index) const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

// What metrics_json() adds to the figures: the heatmap of one rig (an index of rig(), from
// find_rig()), or none (-1, or any index >= rig_count()).
struct MetricsJsonOptions {
  long heatmap_rig = -1;
};

// The figures as one JSON object, the text `rigstream metrics` prints and the C ABI returns
// (rs_metrics_json), so both are the same bytes: {"fps", "frames", "rigs": [...], "teams": [...]}
// and optionally "heatmap" (docs/cli.md describes the fields). Numbers are the shortest text that parses
// back to the same double (std::to_chars without a format, written out by hand because the
// WebAssembly toolchain's library lacks it); non-finite ones are the strings "NaN", "Infinity".
std::string metrics_json(const MotionMetrics& metrics, const MetricsJsonOptions& options = {});

// Appends one number as metrics_json() writes it (public so tests can hold it against
// std::to_chars on the native toolchain).
void append_json_number(std::string& out, double value);

// Appends `text` as a JSON string literal: quote, backslash and control characters escaped, every
// other byte (UTF-8 included) as is. The one JSON string writer of the core and the tools.
void append_json_string(std::string& out, std::string_view text);

}  // namespace rigstream
