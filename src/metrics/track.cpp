// The per-rig track: plausibility, gaps, smoothing, distance, bands and events
// (docs/metrics.md). Everything here depends only on the rig's own samples in frame order, which
// is what makes incremental figures equal batch ones bit for bit.
#include <cmath>

#include "metrics_internal.h"

namespace rigstream {
namespace metrics {
namespace {

int band_of(const MetricsOptions& options, double speed) {
  int band = kWalk;
  while (band < kSprint && speed >= options.band_edges[band]) ++band;
  return band;
}

double cap_of(const MetricsOptions& options, const RigState& rig) {
  return rig.figures.is_ball ? options.max_ball_speed : options.max_person_speed;
}

// Counts an event once, the moment its run of frames reaches `needed`.
void advance_run(bool active, uint32_t frames, uint32_t needed, uint32_t& run, uint32_t& count) {
  if (!active) {
    run = 0;
    return;
  }
  const bool before = run >= needed;
  run = (run > UINT32_MAX - frames) ? UINT32_MAX : run + frames;
  if (!before && run >= needed) ++count;
}

void record_position(const MetricsOptions& options, RigState& rig, int64_t frame, double x, double z) {
  RigMetrics& f = rig.figures;
  ++f.frames;
  f.last_frame = frame;
  f.x = x;
  f.z = z;
  if (options.heatmaps) rig.grid.add(options, x, z);
}

// A new track: no distance from the previous position (a gap or a lasting jump).
void start_track(const MetricsOptions& options, RigState& rig, int64_t frame, double x, double z) {
  rig.active = true;
  rig.prev_rejected = false;
  rig.ring.clear();
  rig.ring.push(Sample{frame, x, z, 0, false});
  rig.sprint_run = rig.accel_run = rig.decel_run = 0;
  rig.figures.speed = 0;
  rig.figures.acceleration = 0;
  ++rig.figures.tracks;
  record_position(options, rig, frame, x, z);
}

// Smoothed speed and its rate of change at the newest sample, over the samples still inside
// the window [frame - N, frame]: displacement / time, and speed change / time.
void smooth(const Derived& d, SampleRing& ring, Sample& s, double& accel, int64_t& span) {
  // Differences of frames of one track are small; `s.frame - window` could underflow.
  while (ring.size() > 0 && s.frame - ring.at(0).frame > static_cast<int64_t>(d.window)) ring.pop_oldest();
  const Sample& oldest = ring.at(0);  // non-empty: the caller bridged at most N frames
  span = s.frame - oldest.frame;
  s.speed = ground_distance(s.x - oldest.x, s.z - oldest.z) * d.fps / static_cast<double>(span);
  s.speed_valid = true;
  accel = 0;
  for (size_t i = 0; i < ring.size(); ++i) {
    const Sample& old = ring.at(i);
    if (!old.speed_valid) continue;
    accel = (s.speed - old.speed) * d.fps / static_cast<double>(s.frame - old.frame);
    break;
  }
  ring.push(s);
}

void update_events(const MetricsOptions& o, const Derived& d, RigState& rig, uint32_t frames) {
  RigMetrics& f = rig.figures;
  advance_run(f.speed >= o.sprint_speed, frames, d.sprint_frames, rig.sprint_run, f.sprints);
  advance_run(f.acceleration > o.accel_threshold, frames, d.accel_frames, rig.accel_run,
              f.accelerations);
  advance_run(f.acceleration < -o.accel_threshold, frames, d.accel_frames, rig.decel_run,
              f.decelerations);
}

// Integrates an accepted step of `step` metres over `frames` frames ending at the new sample.
void accept(const MetricsOptions& o, const Derived& d, RigState& rig, int64_t frame, double x,
            double z, double step, uint32_t frames) {
  RigMetrics& f = rig.figures;
  Sample s{frame, x, z, 0, false};
  int64_t span = 0;
  smooth(d, rig.ring, s, f.acceleration, span);
  f.speed = s.speed;
  // Half a window at least: the first one or two steps of a track are too noisy for a record.
  if (2 * span >= static_cast<int64_t>(d.window) && s.speed > f.top_speed) f.top_speed = s.speed;
  const int band = band_of(o, s.speed);
  f.distance += step;
  f.band_distance[band] += step;
  rig.band_frames[band] += frames;
  f.band_seconds[band] = static_cast<double>(rig.band_frames[band]) / d.fps;
  update_events(o, d, rig, frames);
  record_position(o, rig, frame, x, z);
}

}  // namespace

void SampleRing::push(const Sample& s) {
  if (size_ == slots_.size()) pop_oldest();
  slots_[wrap(head_ + size_)] = s;
  ++size_;
}

// One sample of a rig. Rejected: a frame at or before the last one fed (overlap) and a
// non-finite position (treated as absent). A step faster than the cap is a glitch, skipped; the
// next plausible sample is bridged to the last accepted one (within a window), unless it is
// plausible from the glitch itself, in which case the rig really jumped and a new track starts.
void feed_sample(const MetricsOptions& o, const Derived& d, RigState& rig, int64_t frame,
                 double x, double z) {
  if (rig.seen && frame <= rig.last_seen) return;
  if (!std::isfinite(x) || !std::isfinite(z)) return;
  // frame > last_seen here, so frame - 1 cannot overflow (last_seen + 1 could, at INT64_MAX).
  const bool contiguous = rig.active && frame - 1 == rig.last_seen;
  rig.seen = true;
  rig.last_seen = frame;
  // The last accepted sample may lie behind rejected ones: bridge at most a window of them.
  if (!contiguous || frame - rig.ring.newest().frame > static_cast<int64_t>(d.window)) {
    start_track(o, rig, frame, x, z);
    return;
  }
  const Sample& last = rig.ring.newest();
  const int64_t frames = frame - last.frame;
  const double step = ground_distance(x - last.x, z - last.z);
  const double cap = cap_of(o, rig);
  if (step * d.fps > cap * static_cast<double>(frames)) {
    if (rig.prev_rejected && ground_distance(x - rig.prev_x, z - rig.prev_z) * d.fps <= cap) {
      start_track(o, rig, frame, x, z);
      return;
    }
    ++rig.figures.glitches;
    rig.prev_rejected = true;
    rig.prev_x = x;
    rig.prev_z = z;
    return;
  }
  rig.prev_rejected = false;
  accept(o, d, rig, frame, x, z, step, static_cast<uint32_t>(frames));
}

}  // namespace metrics
}  // namespace rigstream
