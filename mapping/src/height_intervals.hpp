#pragma once
// The bounded set of height intervals of one cell (seed 002, Section 3): the heights that fell
// into the cell, as disjoint [lo, hi] intervals sorted upwards, joined when closer than `join`
// (10 cm). A gap between two intervals higher than the robot means the space below is passable
// (a bridge deck, a canopy). The set holds at most `capacity` intervals: when a new one would
// not fit, the two neighbours with the smallest gap are merged, which keeps the largest gaps,
// the only ones that can be passable.
//
// The hull of the set is exactly [lowest, highest height]: intervals only grow and merge, never
// shrink, so the cell keeps no separate min and max.
#include <cstdint>

namespace tnr::mapping::detail {

struct Interval {
  float lo = 0, hi = 0;
};

// The full set gets a new interval: of the count+1 intervals it would have, the adjacent pair
// with the smallest gap is merged (out of line: it is the rare case).
std::uint8_t add_to_full_intervals(Interval* iv, std::uint8_t count, int k, float z) noexcept;

// Adds height z to the `count` intervals at `iv` (room for `capacity`); returns the new count.
// Inline: it runs once per inserted point.
inline std::uint8_t add_to_intervals(Interval* iv, std::uint8_t count, int capacity, float z, float join) noexcept {
  // Find the first interval whose top (extended by the join distance) reaches z.
  int k = 0;
  while (k < count && iv[k].hi + join < z) ++k;
  if (k < count && iv[k].lo - join <= z) {
    // Inside or close enough: extend, then absorb neighbours the extension brought within reach.
    if (z < iv[k].lo) iv[k].lo = z;
    if (z > iv[k].hi) iv[k].hi = z;
    int n = count;
    if (k > 0 && iv[k].lo - iv[k - 1].hi < join) {
      iv[k - 1].hi = iv[k].hi;
      for (int m = k; m + 1 < n; ++m) iv[m] = iv[m + 1];
      --n;
      --k;
    }
    if (k + 1 < n && iv[k + 1].lo - iv[k].hi < join) {
      iv[k].hi = iv[k + 1].hi;
      for (int m = k + 1; m + 1 < n; ++m) iv[m] = iv[m + 1];
      --n;
    }
    return static_cast<std::uint8_t>(n);
  }
  if (count >= capacity) return add_to_full_intervals(iv, count, k, z);
  // A new interval at position k.
  for (int m = count; m > k; --m) iv[m] = iv[m - 1];
  iv[k] = {z, z};
  return static_cast<std::uint8_t>(count + 1);
}

}  // namespace tnr::mapping::detail
