#pragma once
// Simulated HDL-32E scans for the ICP tests and the displacement study: the sensor's 32 laser
// elevations (-30.67 to +10.67 deg, 1.33 deg apart) swept over 360 deg, each ray cast straight
// into a sim::World at one pose (no motion, no packets: the geometry is what ICP needs), with
// Gaussian range noise. Points in the sensor frame.
#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>
#include <vector>

#include "world.hpp"

namespace tnr::test {

inline std::vector<Eigen::Vector3f> cast_hdl32e_scan(const sim::World& world, const Eigen::Isometry3d& T_world_sensor,
                                                     double max_range_m = 60.0, int azimuth_steps = 1800,
                                                     double noise_sd_m = 0.01, std::uint64_t seed = 1) {
  std::vector<Eigen::Vector3f> out;
  out.reserve(static_cast<std::size_t>(32 * azimuth_steps));
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, noise_sd_m);
  for (int a = 0; a < azimuth_steps; ++a) {
    const double az = 2.0 * std::numbers::pi * a / azimuth_steps;
    for (int l = 0; l < 32; ++l) {
      const double el = (-30.67 + 1.33 * l) * std::numbers::pi / 180.0;
      const Eigen::Vector3d d_sensor(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
      sim::Ray ray{T_world_sensor.translation(), (T_world_sensor.linear() * d_sensor).normalized()};
      sim::Hit hit;
      if (!world.cast(ray, 0.0, 0.5, max_range_m, hit)) continue;
      const double r = hit.range + (noise_sd_m > 0 ? noise(rng) : 0.0);
      out.push_back((d_sensor * r).cast<float>());
    }
  }
  return out;
}

// The sensor pose on the ground at (x, y) heading yaw, 0.8 m up (the Husky's mast).
inline Eigen::Isometry3d sensor_pose(const sim::World& world, double x, double y, double yaw) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(x, y, world.ground_height(x, y) + 0.8);
  return T;
}

}  // namespace tnr::test
