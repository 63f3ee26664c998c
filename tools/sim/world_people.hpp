#pragma once
// People walking: a body cylinder and a head sphere moving along a path at a steady pace. The
// position is a pure function of time, so any firing at any time sees a consistent crowd.
#include <Eigen/Core>
#include <array>
#include <cstdint>

namespace tnr::sim {

struct Person {
  // The path: up to 4 corners; a loop returns to the first, otherwise it walks back and forth.
  std::array<Eigen::Vector2d, 4> corners{};
  int corner_count = 2;
  bool loop = false;
  double speed = 1.2;  // m/s
  double phase = 0;    // metres along the path at t = 0
  double radius = 0.22, body_height = 1.45, head_radius = 0.11;
  double reflectivity = 0.4;
  std::uint32_t surface = 0;  // body; the head is surface + 1

  double path_length() const noexcept;  // one full cycle (there and back for a non-loop)
  Eigen::Vector2d position(double t_s) const noexcept;
};

}  // namespace tnr::sim
