#pragma once
// The map's envelope as the closed-loop repeat keeps to it (seed 001; docs/envelope.md "Using
// the envelope"): for each node, by its index in the map, how far left and right of the taught
// path the robot may be before the off-path rule stops it, and the lateral offset the tracker
// follows there (the requested one, kept `margin` inside the corridor). A map without an
// envelope has no table: the prune ellipsoid's y semi-axis either side, the offset as asked.
#include <algorithm>
#include <cstddef>
#include <span>

namespace tnr::runtime {

struct NodeCorridor {
  double left_m = 0;   // >= 0
  double right_m = 0;  // >= 0, as a distance to the right
};

// The offset to follow at a node: `requested_m` clamped to [-(right - margin), left - margin],
// and to 0 where the corridor is narrower than the margin.
inline double reference_offset(const NodeCorridor& c, double requested_m, double margin_m) noexcept {
  const double left = std::max(0.0, c.left_m - margin_m), right = std::max(0.0, c.right_m - margin_m);
  return std::clamp(requested_m, -right, left);
}

// Node `index`'s corridor, or `uniform_m` either side when the table has none for it.
inline NodeCorridor corridor_at(std::span<const NodeCorridor> table, std::size_t index, double uniform_m) noexcept {
  return index < table.size() ? table[index] : NodeCorridor{uniform_m, uniform_m};
}

}  // namespace tnr::runtime
