#pragma once
// Scenes with known answers for the elevation-map tests: dense point sets on analytic surfaces
// (ground, walls, a bridge deck, a curb, a tree), and an HDL-32E-like scan of a simulated world.
#include <Eigen/Geometry>
#include <cmath>
#include <random>
#include <vector>

#include "world.hpp"

namespace tnr::test {

struct Scene {
  std::vector<Eigen::Vector3f> world;  // map-frame points
  std::mt19937 rng{7};
  float noise = 0.01f;  // sigma of the height noise (m)

  void add(double x, double y, double z) {
    std::normal_distribution<float> n(0.0f, noise);
    world.emplace_back(static_cast<float>(x), static_cast<float>(y), static_cast<float>(z) + n(rng));
  }
  // Horizontal patch z = z0 + gx x + gy y over [x0,x1] x [y0,y1], one point every `step`.
  void patch(double x0, double x1, double y0, double y1, double z0, double step = 0.025, double gx = 0, double gy = 0) {
    for (double x = x0; x <= x1; x += step)
      for (double y = y0; y <= y1; y += step) add(x, y, z0 + gx * x + gy * y);
  }
  // Vertical wall x = xw over y in [y0,y1], z in [z0,z1].
  void wall_x(double xw, double y0, double y1, double z0, double z1, double step = 0.025) {
    for (double y = y0; y <= y1; y += step)
      for (double z = z0; z <= z1; z += step) add(xw, y, z);
  }
  // Vertical face y = yw over x in [x0,x1], z in [z0,z1].
  void wall_y(double yw, double x0, double x1, double z0, double z1, double step = 0.025) {
    for (double x = x0; x <= x1; x += step)
      for (double z = z0; z <= z1; z += step) add(x, yw, z);
  }
  // A vertical cylinder (trunk) of radius r centred at (cx, cy), z in [z0, z1].
  void cylinder(double cx, double cy, double r, double z0, double z1, double step = 0.02) {
    const int around = static_cast<int>(2 * M_PI * r / step) + 8;
    for (double z = z0; z <= z1; z += step)
      for (int k = 0; k < around; ++k) {
        const double a = 2 * M_PI * k / around;
        add(cx + r * std::cos(a), cy + r * std::sin(a), z);
      }
  }
  // Points in the sensor frame, the sensor at pose T_map_sensor.
  std::vector<Eigen::Vector3f> in_sensor_frame(const Eigen::Isometry3d& T_map_sensor) const {
    const Eigen::Isometry3f inv = T_map_sensor.inverse().cast<float>();
    std::vector<Eigen::Vector3f> out;
    out.reserve(world.size());
    for (const auto& p : world) out.push_back(inv * p);
    return out;
  }
};

inline Eigen::Isometry3d sensor_at(double x, double y, double z, double roll = 0, double pitch = 0, double yaw = 0) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(x, y, z);
  T.linear() = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  return T;
}

// One revolution of an HDL-32E-like pattern (32 lasers from -30.67 to +10.67 deg, 0.16 deg
// azimuth steps: 72,000 rays) cast into a simulated world; points in the sensor frame.
inline std::vector<Eigen::Vector3f> hdl32e_scan(const sim::World& world, const Eigen::Isometry3d& T_world_sensor) {
  std::vector<Eigen::Vector3f> pts;
  pts.reserve(72000);
  for (int a = 0; a < 2250; ++a) {
    const double az = a * 0.16 * M_PI / 180.0;
    for (int k = 0; k < 32; ++k) {
      const double el = (-30.67 + k * (41.34 / 31.0)) * M_PI / 180.0;
      const Eigen::Vector3d d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
      sim::Ray ray{T_world_sensor.translation(), T_world_sensor.linear() * d};
      sim::Hit hit;
      if (world.cast(ray, 0.0, 0.5, 100.0, hit)) pts.push_back((d * hit.range).cast<float>());
    }
  }
  return pts;
}

}  // namespace tnr::test
