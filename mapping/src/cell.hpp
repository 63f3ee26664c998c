#pragma once
// One cell of the elevation map and its per-measurement update: the Kalman height of seed 002
// eq. (1)-(2) and a running (Welford) mean and spread of all heights that fell into it. The
// spread is what marks a cell "not observed from above" (Section 3); the Kalman variance is
// the confidence of the fused height and goes to ICP (eq. 3's Mahalanobis weights).
//
// Layout: one cell is one 64-byte cache line holding everything a point updates, its height
// intervals included (up to kInlineIntervals of them, the shipped config's 4). A scan's
// consecutive returns land in cells far apart in a 10 MiB grid, so the insert costs what it
// misses in the cache: one line a point, not two as with the intervals in a separate array.
// The lowest and highest return are the hull of the intervals (height_intervals.hpp), so they
// take no room of their own.
#include <cstdint>

#include "height_intervals.hpp"
#include "tnr/mapping/kalman_height.hpp"
#include "tnr/mapping/point_class.hpp"

namespace tnr::mapping::detail {

// Derived state, recomputed by classify() from the cell's own data (intervals, spread).
enum CellFlag : std::uint8_t {
  kQueued = 1,    // on the touched list
  kDirty = 2,     // on the reclassify list
  kVertical = 4,  // spread over the threshold (and no passable gap)
  kGap = 8,       // an interval gap higher than the robot above a thin lowest interval
};

// Intervals kept inside the cell; a config asking for more keeps them all in a side array.
inline constexpr int kInlineIntervals = 4;

struct alignas(64) Cell {
  // Kalman height (eq. 1) and variance (eq. 2); doubles would not buy anything at the 1 cm level.
  float height = 0, variance = 0;
  // Welford: running mean and sum of squared deviations of every height in the cell.
  float mean = 0, m2 = 0;
  // The height the neighbourhood tests use: the middle of the lowest interval for gap cells
  // (the ground under a bridge), the fused height otherwise. Set by classify().
  float surface = 0;
  std::uint32_t count = 0;
  std::uint8_t intervals = 0;
  PointClass cls = PointClass::Unknown;
  std::uint8_t flags = 0;
  Interval iv[kInlineIntervals] = {};  // sorted upwards; see ElevationMap::Impl::intervals_of

  float spread() const noexcept { return count > 1 ? m2 / static_cast<float>(count) : 0.0f; }
};
static_assert(sizeof(Cell) == 64, "one cell, one cache line");

// Fuses one height z with sensor variance r into the cell (everything but the intervals, which
// also give the lowest and highest return).
inline void fuse_height(Cell& c, float z, float r) noexcept {
  if (c.count == 0) {
    // No prior: the first measurement is the estimate (eq. 1-2 with an infinite prior variance).
    c.height = z;
    c.variance = r;
    c.mean = z;
    c.m2 = 0;
    c.count = 1;
    return;
  }
  const HeightEstimate e = kalman_height_update({c.height, c.variance}, z, r);
  c.height = static_cast<float>(e.mean);
  c.variance = static_cast<float>(e.variance);
  ++c.count;
  const float d = z - c.mean;
  c.mean += d / static_cast<float>(c.count);
  c.m2 += d * (z - c.mean);
}

}  // namespace tnr::mapping::detail
