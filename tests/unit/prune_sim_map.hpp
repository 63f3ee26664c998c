#pragma once
// Test and benchmark support for the pruner: a dense topometric map of a simulated world, the
// way seed 000 recorded its teach passes (a node every 0.2 m along the route), with ground-truth
// relative poses as edges. Each node's scan is the HDL-32E's 32 lasers cast from a static pose
// (World::cast, no motion distortion: the pruner's inputs are de-skewed local maps anyway),
// with range noise, voxel-downsampled as the ICP's input.
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "tnr/firmware_iface/hdl32e_lasers.hpp"
#include "tnr/localisation/compound_edge.hpp"
#include "tnr/localisation/voxel_grid.hpp"
#include "tnr/mapping/feature_cloud.hpp"
#include "world.hpp"

namespace tnr::testing {

struct SimMapOptions {
  std::string world = "hallway";  // config/worlds/NAME.yaml
  std::size_t nodes = 40;
  double spacing_m = 0.2;         // seed 000's dense teach
  double start_m = 0.0;           // where along the route the first node is
  double azimuth_step_deg = 0.4;  // the real sensor fires every ~0.16 deg at 600 rpm; coarser is
                                  // enough once voxelised and keeps the tests fast
  double voxel_m = 0.25;          // config/icp.yaml's input voxel
  double sensor_height_m = 0.62;  // config/husky_a200.yaml's lidar extrinsic z
  double range_noise_m = 0.02;
  double max_range_m = 100.0;
  std::uint64_t world_seed = 1;
  int threads = 2;
};

struct SimDenseMap {
  std::vector<Eigen::Isometry3d> poses;  // world <- sensor, per node
  std::vector<loc::RelativeEdge> edges;  // true T_{i,i+1}
  std::vector<mapping::FeatureCloud> clouds;
};

// A point `s` metres along the polyline (clamped to its ends).
inline Eigen::Vector2d route_point(const std::vector<sim::Waypoint>& route, double s) {
  s = std::max(s, 0.0);
  for (std::size_t i = 0; i + 1 < route.size(); ++i) {
    const Eigen::Vector2d a(route[i].x, route[i].y), b(route[i + 1].x, route[i + 1].y);
    const double len = (b - a).norm();
    if (s <= len || i + 2 == route.size()) return a + (b - a) * std::min(s / len, 1.0);
    s -= len;
  }
  return {route.front().x, route.front().y};
}

// The sensor pose at s: heading along a chord of +-0.8 m (a driven path rounds the polyline's
// corners), height and tilt from the terrain.
inline Eigen::Isometry3d route_pose(const sim::World& world, double s, double height) {
  const auto& route = world.route();
  const Eigen::Vector2d p = route_point(route, s);
  const Eigen::Vector2d d = route_point(route, s + 0.8) - route_point(route, s - 0.8);
  const double yaw = std::atan2(d.y(), d.x());
  const Eigen::Vector2d g = world.ground_gradient(p.x(), p.y());
  const Eigen::Vector3d up = Eigen::Vector3d(-g.x(), -g.y(), 1.0).normalized();
  const Eigen::Matrix3d tilt = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), up).toRotationMatrix();
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = tilt * Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(p.x(), p.y(), world.ground_height(p.x(), p.y())) + up * height;
  return T;
}

inline mapping::FeatureCloud cast_scan(const sim::World& world, const Eigen::Isometry3d& pose,
                                       const SimMapOptions& o, std::uint64_t seed) {
  const int azimuths = static_cast<int>(std::lround(360.0 / o.azimuth_step_deg));
  mapping::FeatureCloud raw(static_cast<std::size_t>(azimuths) * 32);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, o.range_noise_m);
  for (int a = 0; a < azimuths; ++a) {
    const double az = a * o.azimuth_step_deg * std::numbers::pi / 180.0;
    for (double w_deg : fw::hdl32e::kNominalVerticalDeg) {
      const double w = w_deg * std::numbers::pi / 180.0;
      const Eigen::Vector3d d(std::cos(w) * std::cos(az), std::cos(w) * std::sin(az), std::sin(w));
      sim::Ray ray{pose.translation(), pose.linear() * d};
      sim::Hit hit;
      if (!world.cast(ray, 0.0, 0.3, o.max_range_m, hit)) continue;
      raw.push((d * (hit.range + noise(rng))).cast<float>(), mapping::PointClass::Unknown);
    }
  }
  if (o.voxel_m <= 0) return raw;
  mapping::FeatureCloud out(raw.size());
  loc::VoxelGrid grid(raw.size());
  grid.downsample(raw, o.voxel_m, out);
  return out;
}

inline SimDenseMap make_sim_dense_map(const SimMapOptions& o) {
  const sim::World world = sim::World::load(o.world, o.world_seed, o.world_seed);
  SimDenseMap m;
  for (std::size_t i = 0; i < o.nodes; ++i)
    m.poses.push_back(route_pose(world, o.start_m + static_cast<double>(i) * o.spacing_m, o.sensor_height_m));
  for (std::size_t i = 0; i + 1 < o.nodes; ++i) {
    loc::RelativeEdge e;
    e.T = m.poses[i].inverse() * m.poses[i + 1];
    e.covariance = loc::Covariance6::Identity() * 1e-4;  // teach ICP's order of magnitude
    m.edges.push_back(e);
  }
  m.clouds.resize(o.nodes);
  std::vector<std::thread> workers;
  const int threads = std::max(1, o.threads);
  for (int t = 0; t < threads; ++t)
    workers.emplace_back([&, t] {
      for (std::size_t i = static_cast<std::size_t>(t); i < o.nodes; i += static_cast<std::size_t>(threads))
        m.clouds[i] = cast_scan(world, m.poses[i], o, o.world_seed * 7919 + i);
    });
  for (auto& w : workers) w.join();
  return m;
}

}  // namespace tnr::testing
