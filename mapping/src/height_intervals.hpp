#pragma once
// The bounded set of height intervals of one cell (seed 002, Section 3): the heights that fell
// into the cell, as disjoint [lo, hi] intervals sorted upwards, joined when closer than `join`
// (10 cm). A gap between two intervals higher than the robot means the space below is passable
// (a bridge deck, a canopy). The set holds at most `capacity` intervals: when a new one would
// not fit, the two neighbours with the smallest gap are merged, which keeps the largest gaps,
// the only ones that can be passable.
#include <cstdint>

namespace tnr::mapping::detail {

struct Interval {
  float lo = 0, hi = 0;
};

// Adds height z to the `count` intervals at `iv` (room for `capacity`); returns the new count.
std::uint8_t add_to_intervals(Interval* iv, std::uint8_t count, int capacity, float z, float join) noexcept;

// The largest gap between consecutive intervals, and the index of the interval below it.
struct LargestGap {
  float size = 0;
  int below = -1;  // -1: fewer than two intervals
};
LargestGap largest_gap(const Interval* iv, std::uint8_t count) noexcept;

// The lowest gap taller than `min_gap`, or below = -1.
LargestGap lowest_gap_over(const Interval* iv, std::uint8_t count, float min_gap) noexcept;

}  // namespace tnr::mapping::detail
