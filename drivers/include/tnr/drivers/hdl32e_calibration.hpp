#pragma once
// Per-laser geometry of one HDL-32E: vertical angle plus the optional rotation and distance
// corrections a unit's calibration file may carry (ros-drivers' formula: d = raw * 0.002 +
// dist_correction, alpha = azimuth - rot_correction, omega = vert_correction).
#include <array>
#include <cstdint>
#include <string>

namespace tnr::drivers {

struct LaserCorrection {
  double vertical_deg = 0;
  double rotation_deg = 0;
  double distance_m = 0;
};

struct Hdl32eCalibration {
  std::array<LaserCorrection, 32> lasers{};

  // The manual's table, no corrections.
  static Hdl32eCalibration nominal();
  // ring[j] = rank of laser j by elevation (0 = lowest beam), ties broken by laser id.
  std::array<std::uint8_t, 32> rings() const;
  // Empty when usable, else why not (angles outside +-90 deg, not finite, ...).
  std::string validate() const;
};

}  // namespace tnr::drivers
