#pragma once
// Differential-drive (skid-steer) kinematics of the Husky, and the command limits.
// A skid-steer base turns as if its wheels were further apart than they are (the tyres
// scrub): the effective track is the geometric track times a multiplier, as Clearpath's
// diff-drive controller configures it (A300: 0.562 m x 1.75; A200: 0.555 m x 1.875).
#include <array>
#include <cstdint>

namespace tnr::drivers {

struct BaseGeometry {
  double wheel_radius_m = 0.1625;  // A300 control.yaml (the URDF says 0.1651: docs/protocols.md 2.4)
  double track_m = 0.562;
  double track_multiplier = 1.75;
  double effective_track() const noexcept { return track_m * track_multiplier; }
};

struct BaseLimits {
  double max_v_m_s = 2.0, max_a_m_s2 = 2.0;        // A300
  double max_w_rad_s = 2.0, max_alpha_rad_s2 = 4.0;
};

// Wheel order everywhere: RL, FL, FR, RR (the A300's Lynx nodes 101..104).
enum Wheel : std::uint8_t { kRearLeft = 0, kFrontLeft = 1, kFrontRight = 2, kRearRight = 3 };
using WheelSpeeds = std::array<double, 4>;  // rad/s, forward positive

// (v, w) -> wheel rad/s: left = (v - w B/2) / r, right = (v + w B/2) / r.
WheelSpeeds wheel_speeds_for(double v_m_s, double w_rad_s, const BaseGeometry& g) noexcept;
// Side speeds (rad/s) -> (v, w).
void body_twist_from(double left_rad_s, double right_rad_s, const BaseGeometry& g, double& v, double& w) noexcept;

// Clamps (v, w) to the speed limits and moves `state` toward them within the acceleration
// limits over `dt_s`. Returns false (state untouched) for a non-finite command.
struct TwistLimiter {
  double v = 0, w = 0;  // the limited twist last sent
  bool step(double v_target, double w_target, double dt_s, const BaseLimits& limits) noexcept;
  void reset() noexcept { v = w = 0; }
};

}  // namespace tnr::drivers
