#pragma once
// One cell of the elevation map and its per-measurement update: the Kalman height of seed 002
// eq. (1)-(2) and a running (Welford) mean and spread of all heights that fell into it. The
// spread is what marks a cell "not observed from above" (Section 3); the Kalman variance is
// the confidence of the fused height and goes to ICP (eq. 3's Mahalanobis weights).
#include <cstdint>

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

struct Cell {
  // Kalman height (eq. 1) and variance (eq. 2); doubles would not buy anything at the 1 cm level.
  float height = 0, variance = 0;
  // Welford: running mean and sum of squared deviations of every height in the cell.
  float mean = 0, m2 = 0;
  float min_z = 0, max_z = 0;
  // The height the neighbourhood tests use: the lowest traversable elevation for gap cells
  // (the ground under a bridge), the fused height otherwise.
  float surface = 0;
  float lowest = 0;   // top of the lowest interval (seed 002: minimum traversable elevation)
  float overhang = 0; // gap cells: bottom of the interval above the gap (the deck's underside)
  std::uint32_t count = 0;
  std::uint8_t intervals = 0;
  PointClass cls = PointClass::Unknown;
  std::uint8_t flags = 0;

  float spread() const noexcept { return count > 1 ? m2 / static_cast<float>(count) : 0.0f; }
};

// Fuses one height z with sensor variance r into the cell (everything but the intervals).
inline void fuse_height(Cell& c, float z, float r) noexcept {
  if (c.count == 0) {
    // No prior: the first measurement is the estimate (eq. 1-2 with an infinite prior variance).
    c.height = z;
    c.variance = r;
    c.mean = z;
    c.m2 = 0;
    c.min_z = c.max_z = z;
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
  if (z < c.min_z) c.min_z = z;
  if (z > c.max_z) c.max_z = z;
}

}  // namespace tnr::mapping::detail
