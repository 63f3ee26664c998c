// Classification of the cells (seed 002, Section 3 and the classes of Section 4), in two steps:
//  1. each touched cell's own state from its own data: a passable gap in its intervals, or a
//     height spread that says "not observed from above";
//  2. each touched cell and its neighbours (their class depends on it: plane fit, edge test)
//     get their class from that state over the neighbourhood.
// Only what changed since the last call is revisited, so a scan costs what it touched.
#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <algorithm>

#include "elevation_map_impl.hpp"

namespace tnr::mapping {

using detail::Cell;
using detail::Interval;

void ElevationMap::Impl::update_derived(std::size_t slot) noexcept {
  Cell& c = cells[slot];
  c.flags &= static_cast<std::uint8_t>(~(detail::kVertical | detail::kGap));
  if (c.count == 0) return;
  const Interval* iv = intervals_of(slot);
  // A gap passable below: the first gap above the lowest interval is taller than the robot and
  // the lowest interval itself is thin (ground, not a trunk that ends below a canopy). Only the
  // first gap counts: a branch at knee height under a high canopy blocks the way. (The lowest
  // traversable elevation, seed 002's "minimum traversable elevation", is the top of the lowest
  // interval: lowest_of().)
  const bool gap = c.intervals >= 2 && iv[1].lo - iv[0].hi > robot_height_m && iv[0].hi - iv[0].lo <= edge_height_m;
  if (gap) {
    c.flags |= detail::kGap;
    // The middle of the lowest interval, not its top: comparable with the neighbours' fused
    // heights, so that the plane fit sees level ground under a bridge as level.
    c.surface = 0.5f * (iv[0].lo + iv[0].hi);
    return;
  }
  // Seed 002: the variance of the heights of all measurements in the cell over a threshold
  // means it was not observed from above (a wall, a trunk; or a gap now closed by new data).
  if (c.spread() > vertical_m2) c.flags |= detail::kVertical;
  c.surface = c.height;
}

PointClass ElevationMap::Impl::classify_slot(std::size_t slot) const noexcept {
  const Cell& c = cells[slot];
  const auto min_points = static_cast<std::uint32_t>(config.min_points_per_cell);
  if (c.count < min_points) return PointClass::Unknown;
  if (c.flags & detail::kGap) return PointClass::Gap;
  if (c.flags & detail::kVertical) return PointClass::Vertical;

  const int r = config.plane_fit_radius_cells;
  std::ptrdiff_t rows[2 * kMaxFitRadius + 1], cols[2 * kMaxFitRadius + 1];
  grid.neighbourhood(grid.position(slot), r, rows, cols);
  const float res = static_cast<float>(grid.resolution);
  float lowest_neighbour = c.surface;
  // Least squares z = a u + b v + c0 over the neighbourhood (u, v: offsets in metres), with a
  // small ridge on the slopes: where the neighbours are collinear (one ring of the lidar
  // crossing the cell), the unobserved direction is taken as level instead of undefined.
  float suu = 0, suv = 0, svv = 0, su = 0, sv = 0, sw = 0, suw = 0, svw = 0;
  int fit = 0;
  for (int dy = -r; dy <= r; ++dy) {
    if (rows[dy + r] < 0) continue;
    for (int dx = -r; dx <= r; ++dx) {
      if (cols[dx + r] < 0) continue;
      const auto s = static_cast<std::size_t>(rows[dy + r] + cols[dx + r]);
      const Cell& q = cells[s];
      if (q.count < min_points) continue;
      // Edge (seed 002, Sec. 4): more than 20 cm above the neighbouring points, i.e. above the
      // lowest point of an adjacent cell (the foot of a curb, of a box, of a wall).
      if (dx >= -1 && dx <= 1 && dy >= -1 && dy <= 1) lowest_neighbour = std::min(lowest_neighbour, min_z_of(s));
      if (q.flags & detail::kVertical) continue;  // a wall is no part of the surface
      const float u = static_cast<float>(dx) * res, v = static_cast<float>(dy) * res, w = q.surface - c.surface;
      suu += u * u;
      suv += u * v;
      svv += v * v;
      su += u;
      sv += v;
      sw += w;
      suw += u * w;
      svw += v * w;
      ++fit;
    }
  }
  if (c.surface - lowest_neighbour > edge_height_m) return PointClass::Edge;
  if (fit < 2) return PointClass::Above;  // seen from above, but no neighbour to tell the slope
  const float ridge = 1e-3f * res * res;
  Eigen::Matrix3f A;
  A << suu + ridge, suv, su, suv, svv + ridge, sv, su, sv, static_cast<float>(fit);
  const Eigen::Vector3f x = A.ldlt().solve(Eigen::Vector3f(suw, svw, sw));
  // Normal (-a, -b, 1): its elevation exceeds the threshold (83 deg) iff |grad| < tan(7 deg).
  const float slope2 = x(0) * x(0) + x(1) * x(1);
  return slope2 <= max_slope2 ? PointClass::Traversable : PointClass::Above;
}

void ElevationMap::Impl::mark_neighbourhood_dirty(std::size_t slot) noexcept {
  const int r = config.plane_fit_radius_cells;
  std::ptrdiff_t rows[2 * kMaxFitRadius + 1], cols[2 * kMaxFitRadius + 1];
  grid.neighbourhood(grid.position(slot), r, rows, cols);
  for (int dy = 0; dy <= 2 * r; ++dy) {
    if (rows[dy] < 0) continue;
    for (int dx = 0; dx <= 2 * r; ++dx) {
      if (cols[dx] < 0) continue;
      const auto s = static_cast<std::size_t>(rows[dy] + cols[dx]);
      // Branch-free append: neighbourhoods of adjacent touched cells overlap, so whether a
      // cell is already listed is a coin toss the branch predictor loses.
      Cell& q = cells[s];
      dirty[dirty_count] = static_cast<std::uint32_t>(s);
      dirty_count += (q.flags & detail::kDirty) ? 0u : 1u;
      q.flags |= detail::kDirty;
    }
  }
}

void ElevationMap::Impl::classify_all() noexcept {
  for (std::size_t s = 0; s < cells.size(); ++s) update_derived(s);
  for (std::size_t s = 0; s < cells.size(); ++s) {
    cells[s].cls = classify_slot(s);
    cells[s].flags &= static_cast<std::uint8_t>(~(detail::kQueued | detail::kDirty));
  }
  touched_count = 0;
  dirty_count = 0;
  touched_overflow = false;
}

// Asks for the cache lines of a cell's 3 x 3 neighbourhood (storage neighbours; near the
// wrap these are other cells, which costs nothing but the prefetch).
void ElevationMap::Impl::prefetch_neighbourhood(std::size_t slot) const noexcept {
  const auto n = static_cast<std::ptrdiff_t>(grid.n);
  const auto total = static_cast<std::ptrdiff_t>(cells.size());
  for (std::ptrdiff_t d : {-n - 1, -n, -n + 1, std::ptrdiff_t{-1}, std::ptrdiff_t{0}, std::ptrdiff_t{1}, n - 1, n, n + 1}) {
    const std::ptrdiff_t s = static_cast<std::ptrdiff_t>(slot) + d;
    if (s >= 0 && s < total) __builtin_prefetch(&cells[static_cast<std::size_t>(s)]);
  }
}

void ElevationMap::Impl::classify_touched() noexcept {
  if (touched_overflow) {
    classify_all();
    return;
  }
  // The touched cells and their neighbours are scattered over the grid and mostly out of the
  // cache by now: each pass asks for the lines a few cells ahead of the one it works on.
  constexpr std::size_t kAhead = 4;
  // Own state of each touched cell, and its neighbourhood on the reclassify list (the marking
  // does not depend on the derived state, so one pass does both).
  for (std::size_t k = 0; k < touched_count; ++k) {
    if (k + kAhead < touched_count) prefetch_neighbourhood(touched[k + kAhead]);
    update_derived(touched[k]);
    mark_neighbourhood_dirty(touched[k]);
    cells[touched[k]].flags &= static_cast<std::uint8_t>(~detail::kQueued);
  }
  for (std::size_t k = 0; k < dirty_count; ++k) {
    if (k + kAhead < dirty_count) prefetch_neighbourhood(dirty[k + kAhead]);
    Cell& c = cells[dirty[k]];
    c.cls = classify_slot(dirty[k]);
    c.flags &= static_cast<std::uint8_t>(~detail::kDirty);
  }
  touched_count = 0;
  dirty_count = 0;
}

void ElevationMap::classify() noexcept { impl_->classify_touched(); }

}  // namespace tnr::mapping
