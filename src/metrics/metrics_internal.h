// src/metrics/metrics_internal.h — the state behind rigstream::MotionMetrics (internal).
//
// One RigState per rig (its track: a ring of the accepted samples inside the smoothing window,
// the event runs, its heatmap grid) and one TeamState per team. Sizes are fixed when a rig is
// first seen, so add() allocates only for new rigs and growing heatmaps.
#pragma once

#include <cmath>
#include <cstdint>
#include <string>
#include <unordered_map>
#include <vector>

#include "rigstream/metrics.h"

namespace rigstream {
namespace metrics {

// Length of a ground step. Not std::hypot, which is several times slower and guards against an
// overflow that positions widened from float32 cannot reach in double.
inline double ground_distance(double dx, double dz) { return std::sqrt(dx * dx + dz * dz); }

// Frame counts derived from the options and fps once, by the first segment.
struct Derived {
  double fps = 0;
  uint32_t window = 1;         // N: smoothing frames
  uint32_t sprint_frames = 1;  // frames >= sprint_speed that make a sprint
  uint32_t accel_frames = 1;   // frames beyond accel_threshold that make an effort
};

// An accepted sample; `speed_valid` is false for the first sample of a track (no step yet).
struct Sample {
  int64_t frame = 0;
  double x = 0, z = 0, speed = 0;
  bool speed_valid = false;
};

// The last window + 1 accepted samples of a track, oldest first (fixed capacity).
class SampleRing {
 public:
  void init(uint32_t capacity) { slots_.assign(capacity, Sample{}); clear(); }
  void clear() { head_ = 0; size_ = 0; }
  size_t size() const { return size_; }
  // Index arithmetic by comparison, not `%`: this runs for every sample.
  const Sample& at(size_t i) const { return slots_[wrap(head_ + i)]; }
  const Sample& newest() const { return at(size_ - 1); }
  void pop_oldest() { head_ = wrap(head_ + 1); --size_; }
  void push(const Sample& s);  // drops the oldest when full

 private:
  size_t wrap(size_t i) const { return i >= slots_.size() ? i - slots_.size() : i; }
  std::vector<Sample> slots_;
  size_t head_ = 0, size_ = 0;
};

// Beyond this many cells a grid would need more memory than any pitch: a grown grid counts such
// positions as outside, and fixed bounds this large are invalid options.
constexpr int64_t kMaxHeatmapCells = int64_t{1} << 20;
// Cells along one side of fixed bounds (at least 1).
int64_t fixed_extent(double min, double max, double cell);

// Grow-on-demand (or fixed) grid of frame counts (docs/metrics.md, "Heatmaps").
class Grid {
 public:
  void add(const MetricsOptions& options, double x, double z);
  HeatmapView view(const MetricsOptions& options) const;
  void clear();

 private:
  bool cell_of(const MetricsOptions& options, double x, double z, int64_t& ix, int64_t& iz) const;
  bool grow_to(int64_t ix, int64_t iz);
  int64_t ix0_ = 0, iz0_ = 0;    // cell index of cells_[0]
  int64_t nx_ = 0, nz_ = 0;      // allocated extent
  int64_t min_ix_ = 0, max_ix_ = -1, min_iz_ = 0, max_iz_ = -1;  // visited bounding box
  std::vector<uint32_t> cells_;
  uint64_t outside_ = 0;
};

// Frame-count state behind one RigMetrics.
struct RigState {
  RigMetrics figures;
  SampleRing ring;
  bool active = false;        // a track is open
  bool seen = false;
  int64_t last_seen = 0;      // last frame fed for this rig (accepted or rejected)
  bool prev_rejected = false; // the previous sample was rejected, at (prev_x, prev_z)
  double prev_x = 0, prev_z = 0;
  uint64_t band_frames[kSpeedBandCount] = {};
  uint64_t possession_frames = 0;
  uint32_t sprint_run = 0, accel_run = 0, decel_run = 0;
  Grid grid;
};

struct TeamState {
  TeamMetrics figures;
  double sum_x = 0, sum_z = 0, min_x = 0, max_x = 0, min_z = 0, max_z = 0;
  double sum_width = 0, sum_depth = 0, sum_mean_distance = 0;
};

// Per-sample track logic (track.cpp).
void feed_sample(const MetricsOptions& options, const Derived& derived, RigState& rig,
                 int64_t frame, double x, double z);

}  // namespace metrics

struct MotionMetrics::Impl {
  MetricsOptions options;
  metrics::Derived derived;
  bool started = false;  // fps and derived counts fixed
  uint64_t frames = 0;
  int64_t current_frame = 0;
  std::vector<metrics::RigState> rigs;
  std::vector<metrics::TeamState> teams;
  std::unordered_map<std::string, size_t> rig_index;
  std::unordered_map<std::string, int> team_index;
  // Rig indices sorted by id: per-frame figures visit rigs in this order, so that sums and tie
  // breaks do not depend on the order rigs first appeared in (which depends on segmentation).
  std::vector<size_t> by_id;
  std::vector<size_t> segment_rigs;  // the metrics rig of each rig of the last segment
  // Smoothed speed per frame of each rig of the last segment, over the rig's own frames (so at
  // most two thirds of the size of the segment's loc floats): rig i's run starts at
  // trace_offset[i], frame segment.rigs[i].startFrame, and ends at trace_offset[i + 1].
  std::vector<double> trace;
  std::vector<size_t> trace_offset;
  std::vector<int64_t> trace_first;
  std::vector<size_t> present;       // scratch: rigs accepted at the current frame
};

}  // namespace rigstream
