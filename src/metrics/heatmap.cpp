// Heatmap grids (docs/metrics.md, "Heatmaps"): frame counts per cell, either inside fixed
// bounds or growing on demand in cells anchored at 0. Growth doubles the extent in the direction
// needed, so a rig roaming a pitch reallocates a handful of times, not every new cell.
#include <algorithm>
#include <cmath>

#include "metrics_internal.h"

namespace rigstream {
namespace metrics {
namespace {

constexpr int64_t kMaxCells = kMaxHeatmapCells;
// Keeps cell indices far from int64 overflow (such a position is outside any grid anyway).
constexpr double kMaxCellIndex = 1e9;

}  // namespace

int64_t fixed_extent(double min, double max, double cell) {
  return std::max<int64_t>(1, static_cast<int64_t>(std::ceil((max - min) / cell)));
}

// Whether (x, z) falls in a representable cell; fixed bounds index from their minimum.
bool Grid::cell_of(const MetricsOptions& o, double x, double z, int64_t& ix, int64_t& iz) const {
  const double ox = o.heatmap_fixed_bounds ? o.heatmap_min_x : 0.0;
  const double oz = o.heatmap_fixed_bounds ? o.heatmap_min_z : 0.0;
  const double fx = std::floor((x - ox) / o.heatmap_cell), fz = std::floor((z - oz) / o.heatmap_cell);
  if (!(std::fabs(fx) < kMaxCellIndex && std::fabs(fz) < kMaxCellIndex)) return false;
  ix = static_cast<int64_t>(fx);
  iz = static_cast<int64_t>(fz);
  if (!o.heatmap_fixed_bounds) return true;
  if (x >= o.heatmap_max_x || z >= o.heatmap_max_z) return false;
  const int64_t nx = fixed_extent(o.heatmap_min_x, o.heatmap_max_x, o.heatmap_cell);
  const int64_t nz = fixed_extent(o.heatmap_min_z, o.heatmap_max_z, o.heatmap_cell);
  if (ix < 0 || iz < 0) return false;
  // Rounding at the upper edge may land on the extent itself: that cell is the last one.
  ix = std::min(ix, nx - 1);
  iz = std::min(iz, nz - 1);
  return true;
}

// Reallocates so that cell (ix, iz) exists, doubling the extent on the side that lacks it.
bool Grid::grow_to(int64_t ix, int64_t iz) {
  int64_t x0 = ix0_, z0 = iz0_, x1 = ix0_ + nx_, z1 = iz0_ + nz_;
  if (cells_.empty()) {
    x0 = ix - 8, x1 = ix + 8, z0 = iz - 8, z1 = iz + 8;
  }
  if (ix < x0) x0 = std::min(ix, x0 - std::max<int64_t>(nx_, 8));
  if (ix >= x1) x1 = std::max(ix + 1, x1 + std::max<int64_t>(nx_, 8));
  if (iz < z0) z0 = std::min(iz, z0 - std::max<int64_t>(nz_, 8));
  if (iz >= z1) z1 = std::max(iz + 1, z1 + std::max<int64_t>(nz_, 8));
  const int64_t nx = x1 - x0, nz = z1 - z0;
  if (nx > kMaxCells || nz > kMaxCells || nx * nz > kMaxCells) return false;
  std::vector<uint32_t> cells(static_cast<size_t>(nx * nz), 0);
  for (int64_t j = 0; j < nz_; ++j) {
    for (int64_t i = 0; i < nx_; ++i) {
      cells[static_cast<size_t>((j + iz0_ - z0) * nx + (i + ix0_ - x0))] = cells_[static_cast<size_t>(j * nx_ + i)];
    }
  }
  cells_.swap(cells);
  ix0_ = x0, iz0_ = z0, nx_ = nx, nz_ = nz;
  return true;
}

void Grid::add(const MetricsOptions& o, double x, double z) {
  if (o.heatmap_fixed_bounds && cells_.empty()) {
    // The whole fixed grid at once (its size was checked against kMaxHeatmapCells).
    nx_ = fixed_extent(o.heatmap_min_x, o.heatmap_max_x, o.heatmap_cell);
    nz_ = fixed_extent(o.heatmap_min_z, o.heatmap_max_z, o.heatmap_cell);
    cells_.assign(static_cast<size_t>(nx_ * nz_), 0);
  }
  int64_t ix = 0, iz = 0;
  if (!cell_of(o, x, z, ix, iz)) {
    ++outside_;
    return;
  }
  const bool inside = !cells_.empty() && ix >= ix0_ && ix < ix0_ + nx_ && iz >= iz0_ && iz < iz0_ + nz_;
  if (!inside && !grow_to(ix, iz)) {
    ++outside_;
    return;
  }
  uint32_t& cell = cells_[static_cast<size_t>((iz - iz0_) * nx_ + (ix - ix0_))];
  if (cell != UINT32_MAX) ++cell;
  if (max_ix_ < min_ix_) {
    min_ix_ = max_ix_ = ix;
    min_iz_ = max_iz_ = iz;
  }
  min_ix_ = std::min(min_ix_, ix), max_ix_ = std::max(max_ix_, ix);
  min_iz_ = std::min(min_iz_, iz), max_iz_ = std::max(max_iz_, iz);
}

HeatmapView Grid::view(const MetricsOptions& o) const {
  HeatmapView v;
  v.cell = o.heatmap_cell;
  v.outside = outside_;
  // Fixed bounds: always the whole grid (allocated on first use); grown: the visited box.
  int64_t x0 = min_ix_, z0 = min_iz_, x1 = max_ix_ + 1, z1 = max_iz_ + 1;
  if (o.heatmap_fixed_bounds) {
    x0 = 0, z0 = 0;
    x1 = fixed_extent(o.heatmap_min_x, o.heatmap_max_x, o.heatmap_cell);
    z1 = fixed_extent(o.heatmap_min_z, o.heatmap_max_z, o.heatmap_cell);
  }
  v.min_x = (o.heatmap_fixed_bounds ? o.heatmap_min_x : 0.0) + static_cast<double>(x0) * o.heatmap_cell;
  v.min_z = (o.heatmap_fixed_bounds ? o.heatmap_min_z : 0.0) + static_cast<double>(z0) * o.heatmap_cell;
  if (cells_.empty() || x1 <= x0 || z1 <= z0) return v;
  const bool covered = x0 >= ix0_ && z0 >= iz0_ && x1 <= ix0_ + nx_ && z1 <= iz0_ + nz_;
  if (!covered) return v;  // fixed bounds not yet allocated up to their edge: see add()
  v.nx = static_cast<uint32_t>(x1 - x0);
  v.nz = static_cast<uint32_t>(z1 - z0);
  v.stride = static_cast<size_t>(nx_);
  v.frames = cells_.data() + static_cast<size_t>((z0 - iz0_) * nx_ + (x0 - ix0_));
  return v;
}

void Grid::clear() {
  *this = Grid();
}

}  // namespace metrics
}  // namespace rigstream
