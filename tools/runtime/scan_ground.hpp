#pragma once
// The obstacle rule's ground: the lowest return of the current scan in each 0.1 m bin of the
// box ahead of the robot (its base frame), so that a point's height is measured from the
// ground right round it (a box's foot, a ramp's own surface), in the scan's own frame.
//
// Not the robot's plane: a ramp rising ahead of a robot still on the flat stands above it
// (the underpass's crease stopped the robot). Not the elevation map's heights either: those
// were fused node after node, and the map frame's height drifts from node to node on a ramp
// (teach's chain: 0.48 m over the 86 m loop), so the map's ground ahead stood 0.15 m off the
// scan's and stopped the robot for good at the ramp's top (docs/closed_loop.md).
// Fixed memory: the grid is sized at construction for the largest box.
#include <Eigen/Core>
#include <cstddef>
#include <optional>
#include <vector>

namespace tnr::runtime {

class ScanGround {
 public:
  static constexpr float kBinM = 0.1f;
  // Bins for x in [0, x_max_m], y in [-y_half_m, y_half_m] (base frame, metres).
  ScanGround(double x_max_m, double y_half_m);
  void clear() noexcept;
  // A return at `b` (base frame); outside the grid it is ignored.
  void add(const Eigen::Vector3f& b) noexcept;
  // The lowest return within `radius_m` (in the plane) of `b`; none when no bin there holds one.
  std::optional<float> lowest_near(const Eigen::Vector3f& b, double radius_m) const noexcept;

 private:
  bool bin_of(float x, float y, int& ix, int& iy) const noexcept;
  int nx_, ny_;
  float y_half_;
  std::vector<float> lowest_;  // nx_ * ny_, +inf: no return
};

}  // namespace tnr::runtime
