// rigstream::MotionMetrics (rigstream/metrics.h): the frame loop over decoded segments, rig and
// team registration, and the per-frame team and ball figures. The per-rig track is track.cpp.
#include <algorithm>
#include <limits>
#include <cmath>

#include "metrics_internal.h"

namespace rigstream {
namespace {

using metrics::RigState;
using metrics::TeamState;

constexpr double kMaxWindowSeconds = 60;  // keeps the per-rig ring small whatever the options

uint32_t frames_for(double seconds, double fps) {
  return static_cast<uint32_t>(std::max(1.0, std::round(seconds * fps)));
}

bool positive(double v) { return std::isfinite(v) && v > 0; }

const char* options_problem(const MetricsOptions& o) {
  if (!positive(o.smoothing_seconds) || o.smoothing_seconds > kMaxWindowSeconds)
    return "smoothing_seconds must be in (0, 60]";
  const double* e = o.band_edges;
  if (!(positive(e[0]) && e[0] < e[1] && e[1] < e[2] && std::isfinite(e[2])))
    return "band_edges must be positive, finite and increasing";
  if (!positive(o.sprint_speed) || !positive(o.accel_threshold) || !positive(o.max_person_speed) ||
      !positive(o.max_ball_speed) || !std::isfinite(o.possession_radius))
    return "speeds, thresholds and caps must be positive and finite";
  if (!std::isfinite(o.sprint_min_seconds) || !std::isfinite(o.accel_min_seconds) ||
      o.sprint_min_seconds > 3600 || o.accel_min_seconds > 3600)
    return "sprint_min_seconds and accel_min_seconds must be finite, at most 3600";
  if (!positive(o.heatmap_cell)) return "heatmap_cell must be positive";
  if (!o.heatmap_fixed_bounds) return nullptr;
  const double w = o.heatmap_max_x - o.heatmap_min_x, h = o.heatmap_max_z - o.heatmap_min_z;
  if (!positive(w) || !positive(h)) return "fixed heatmap bounds need min < max";
  if (w / o.heatmap_cell * (h / o.heatmap_cell) > static_cast<double>(metrics::kMaxHeatmapCells))
    return "fixed heatmap bounds hold more than 2^20 cells";
  return nullptr;
}

// Team of a rig id: an explicit option wins, else the prefix before the last '-'.
std::string team_of(const MetricsOptions& o, const std::string& id) {
  for (const auto& entry : o.teams) {
    if (entry.first == id) return entry.second;
  }
  const size_t dash = id.rfind('-');
  return dash == std::string::npos || dash == 0 ? std::string() : id.substr(0, dash);
}

// A segment the frame loop can index safely (decode_segment guarantees all of this; a Segment
// built by hand might not).
Error check_segment(const Segment& s) {
  if (!positive(s.fps)) return make_error(ErrorCode::invalid_argument, "header.fps", "fps must be > 0");
  if (s.endFrame < s.startFrame)
    return make_error(ErrorCode::invalid_argument, "header.endFrame", "endFrame < startFrame");
  for (size_t i = 0; i < s.rigs.size(); ++i) {
    const Rig& r = s.rigs[i];
    const FieldRange& loc = r.field(Field::loc);
    if (r.startFrame < s.startFrame || r.endFrame > s.endFrame || r.endFrame < r.startFrame)
      return make_error(ErrorCode::invalid_argument, "rigs[" + std::to_string(i) + "]",
                        "rig frames outside the header's");
    if (loc.count / 3 < r.frame_count() || loc.offset > s.arena.size() ||
        s.arena.size() - loc.offset < loc.count)
      return make_error(ErrorCode::invalid_argument, "rigs[" + std::to_string(i) + "].loc",
                        "loc does not cover the rig's frames");
  }
  return {};
}

}  // namespace

const char* speed_band_name(int band) noexcept {
  static const char* const kNames[kSpeedBandCount] = {"walk", "jog", "run", "sprint"};
  return band >= 0 && band < kSpeedBandCount ? kNames[band] : "";
}

MotionMetrics::MotionMetrics(MetricsOptions options) : impl_(new Impl) {
  impl_->options = std::move(options);
}
MotionMetrics::~MotionMetrics() = default;
MotionMetrics::MotionMetrics(MotionMetrics&&) noexcept = default;
MotionMetrics& MotionMetrics::operator=(MotionMetrics&&) noexcept = default;

const MetricsOptions& MotionMetrics::options() const noexcept { return impl_->options; }
double MotionMetrics::fps() const noexcept { return impl_->derived.fps; }
uint64_t MotionMetrics::frames() const noexcept { return impl_->frames; }
int64_t MotionMetrics::current_frame() const noexcept { return impl_->current_frame; }
size_t MotionMetrics::rig_count() const noexcept { return impl_->rigs.size(); }
size_t MotionMetrics::team_count() const noexcept { return impl_->teams.size(); }

const RigMetrics& MotionMetrics::rig(size_t index) const {
  static const RigMetrics kNone;
  return index < impl_->rigs.size() ? impl_->rigs[index].figures : kNone;
}

const TeamMetrics& MotionMetrics::team(size_t index) const {
  static const TeamMetrics kNone;
  return index < impl_->teams.size() ? impl_->teams[index].figures : kNone;
}

long MotionMetrics::find_rig(const std::string& id) const {
  const auto it = impl_->rig_index.find(id);
  return it == impl_->rig_index.end() ? -1 : static_cast<long>(it->second);
}

HeatmapView MotionMetrics::heatmap(size_t rig_index) const {
  if (rig_index >= impl_->rigs.size()) return HeatmapView{};
  return impl_->rigs[rig_index].grid.view(impl_->options);
}

SpeedTraceView MotionMetrics::speed_trace(size_t rig_index) const {
  const Impl& m = *impl_;
  for (size_t i = 0; i < m.segment_rigs.size(); ++i) {
    if (m.segment_rigs[i] == rig_index)
      return SpeedTraceView{m.trace_first[i], m.trace_offset[i + 1] - m.trace_offset[i], m.trace.data() + m.trace_offset[i]};
  }
  return SpeedTraceView{};
}

void MotionMetrics::reset() {
  MetricsOptions options = std::move(impl_->options);
  impl_.reset(new Impl);
  impl_->options = std::move(options);
}

namespace {

int register_team(MotionMetrics::Impl& m, const std::string& team) {
  if (team.empty()) return -1;
  const auto it = m.team_index.find(team);
  if (it != m.team_index.end()) return it->second;
  const int index = static_cast<int>(m.teams.size());
  m.teams.emplace_back();
  m.teams.back().figures.id = team;
  m.team_index.emplace(team, index);
  return index;
}

size_t register_rig(MotionMetrics::Impl& m, const Rig& rig) {
  const auto it = m.rig_index.find(rig.id);
  if (it != m.rig_index.end()) return it->second;
  RigState state;
  RigMetrics& f = state.figures;
  f.id = rig.id;
  f.type = rig.type;
  f.is_ball = rig.type == m.options.ball_type;
  f.team = f.is_ball ? std::string() : team_of(m.options, rig.id);
  f.team_index = register_team(m, f.team);
  state.ring.init(m.derived.window + 1);
  const size_t index = m.rigs.size();
  m.rigs.push_back(std::move(state));
  m.rig_index.emplace(rig.id, index);
  const auto at = std::lower_bound(m.by_id.begin(), m.by_id.end(), rig.id,
                                   [&](size_t r, const std::string& id) { return m.rigs[r].figures.id < id; });
  m.by_id.insert(at, index);
  m.present.reserve(m.rigs.size());  // the frame loop then never allocates
  return index;
}

Error start(MotionMetrics::Impl& m, double fps) {
  if (m.started) {
    if (fps == m.derived.fps) return {};
    return make_error(ErrorCode::invalid_argument, "header.fps",
                      "fps differs from the first segment's (" + std::to_string(m.derived.fps) + ")");
  }
  if (const char* problem = options_problem(m.options))
    return make_error(ErrorCode::invalid_argument, "", std::string("metrics options: ") + problem);
  m.derived.fps = fps;
  m.derived.window = frames_for(m.options.smoothing_seconds, fps);
  m.derived.sprint_frames = frames_for(m.options.sprint_min_seconds, fps);
  m.derived.accel_frames = frames_for(m.options.accel_min_seconds, fps);
  m.started = true;
  return {};
}

void accumulate(TeamState& t, const RigMetrics& r) {
  TeamMetrics& f = t.figures;
  if (f.players == 0) {
    t.sum_x = t.sum_z = 0;
    t.min_x = t.max_x = r.x;
    t.min_z = t.max_z = r.z;
  }
  ++f.players;
  t.sum_x += r.x, t.sum_z += r.z;
  t.min_x = std::min(t.min_x, r.x), t.max_x = std::max(t.max_x, r.x);
  t.min_z = std::min(t.min_z, r.z), t.max_z = std::max(t.max_z, r.z);
}

// Centroid, width and depth of each team with players at this frame; then mean distances.
void team_figures(MotionMetrics::Impl& m) {
  for (TeamState& t : m.teams) t.figures.players = 0;
  for (size_t r : m.present) {
    const RigMetrics& f = m.rigs[r].figures;
    if (f.team_index >= 0) accumulate(m.teams[static_cast<size_t>(f.team_index)], f);
  }
  for (TeamState& t : m.teams) {
    TeamMetrics& f = t.figures;
    if (f.players == 0) continue;
    f.centroid[0] = t.sum_x / f.players;
    f.centroid[1] = t.sum_z / f.players;
    f.width = t.max_x - t.min_x;
    f.depth = t.max_z - t.min_z;
    f.mean_distance = 0;
  }
  for (size_t r : m.present) {
    const RigMetrics& p = m.rigs[r].figures;
    if (p.team_index < 0) continue;
    TeamMetrics& f = m.teams[static_cast<size_t>(p.team_index)].figures;
    f.mean_distance += metrics::ground_distance(p.x - f.centroid[0], p.z - f.centroid[1]);
  }
  for (TeamState& t : m.teams) {
    TeamMetrics& f = t.figures;
    if (f.players == 0) continue;
    f.mean_distance /= f.players;
    ++f.frames;
    t.sum_width += f.width, t.sum_depth += f.depth, t.sum_mean_distance += f.mean_distance;
    const double n = static_cast<double>(f.frames);
    f.average_width = t.sum_width / n;
    f.average_depth = t.sum_depth / n;
    f.average_mean_distance = t.sum_mean_distance / n;
  }
}

// Each present ball: the nearest present player (the smallest id on a tie).
void ball_figures(MotionMetrics::Impl& m) {
  for (size_t b : m.present) {
    RigMetrics& ball = m.rigs[b].figures;
    if (!ball.is_ball) continue;
    ball.nearest_rig = -1;
    for (size_t r : m.present) {
      const RigMetrics& p = m.rigs[r].figures;
      if (p.is_ball) continue;
      // Squared distances while searching; one square root for the winner.
      const double dx = p.x - ball.x, dz = p.z - ball.z, d2 = dx * dx + dz * dz;
      if (ball.nearest_rig < 0 || d2 < ball.nearest_distance) {
        ball.nearest_rig = static_cast<int64_t>(r);
        ball.nearest_distance = d2;
      }
    }
    if (ball.nearest_rig >= 0) ball.nearest_distance = std::sqrt(ball.nearest_distance);
    if (ball.nearest_rig < 0 || ball.nearest_distance > m.options.possession_radius) continue;
    RigState& holder = m.rigs[static_cast<size_t>(ball.nearest_rig)];
    holder.figures.possession_seconds = static_cast<double>(++holder.possession_frames) / m.derived.fps;
  }
}

// Room for every rig-frame of the segment (check_segment bounded each rig's frames by its loc
// floats, which the segment already holds), NaN until a frame is accepted.
void start_trace(MotionMetrics::Impl& m, const Segment& segment) {
  m.trace_offset.assign(1, 0);
  m.trace_first.clear();
  for (const Rig& rig : segment.rigs) {
    m.trace_first.push_back(rig.startFrame);
    m.trace_offset.push_back(m.trace_offset.back() + static_cast<size_t>(rig.frame_count()));
  }
  m.trace.assign(m.trace_offset.back(), std::numeric_limits<double>::quiet_NaN());
}

void finish_frame(MotionMetrics::Impl& m, int64_t frame) {
  m.current_frame = frame;
  ++m.frames;
  m.present.clear();
  for (size_t r : m.by_id) {
    RigState& rig = m.rigs[r];
    const bool here = rig.figures.frames > 0 && rig.figures.last_frame == frame;
    if (here) m.present.push_back(r);
    else if (rig.figures.is_ball) rig.figures.nearest_rig = -1;
  }
  team_figures(m);
  ball_figures(m);
}

}  // namespace

Error MotionMetrics::add(const Segment& segment) {
  Impl& m = *impl_;
  if (Error e = check_segment(segment); e.code != ErrorCode::ok) return e;
  if (Error e = start(m, segment.fps); e.code != ErrorCode::ok) return e;
  m.segment_rigs.clear();
  for (const Rig& rig : segment.rigs) m.segment_rigs.push_back(register_rig(m, rig));
  start_trace(m, segment);
  for (int64_t frame = segment.startFrame;; ++frame) {
    for (size_t i = 0; i < segment.rigs.size(); ++i) {
      const Rig& rig = segment.rigs[i];
      if (frame < rig.startFrame || frame > rig.endFrame) continue;
      const float* loc = segment.data(rig.field(Field::loc)) +
                         3 * (static_cast<uint64_t>(frame) - static_cast<uint64_t>(rig.startFrame));
      RigState& state = m.rigs[m.segment_rigs[i]];
      metrics::feed_sample(m.options, m.derived, state, frame, loc[0], loc[2]);
      if (state.figures.frames > 0 && state.figures.last_frame == frame && state.ring.newest().speed_valid)
        m.trace[m.trace_offset[i] + static_cast<size_t>(static_cast<uint64_t>(frame) - static_cast<uint64_t>(rig.startFrame))] = state.figures.speed;
    }
    if (m.frames == 0 || frame > m.current_frame) finish_frame(m, frame);
    if (frame == segment.endFrame) break;  // not `<=`: endFrame may be INT64_MAX
  }
  return {};
}

}  // namespace rigstream
