#pragma once
// Maps for the store's tests and benchmark: nodes that look like a teach pass's (a ground
// plane and walls around a Husky, ~20k classified points a node, mm-level noise, variances
// from the mapper's range), poses along a gently curving route, one edge per consecutive pair.
#include <Eigen/Geometry>
#include <cmath>
#include <cstring>
#include <random>

#include "tnr/mapping/topometric_map.hpp"

namespace tnr::test {

inline mapping::MapNode make_map_node(std::uint32_t id, std::size_t points, std::size_t raw_points = 0) {
  std::mt19937 rng(1000 + id);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  std::normal_distribution<float> noise(0.0f, 0.01f);
  mapping::MapNode n;
  n.id = id;
  n.time_s = 1355263594.0 + 0.37 * id;
  n.pose = Eigen::Translation3d(0.2 * id, 0.01 * id * id / 10.0, 0.001 * id) *
           Eigen::AngleAxisd(0.002 * id, Eigen::Vector3d::UnitZ());
  n.local_map = mapping::FeatureCloud(points);
  for (std::size_t i = 0; i < points; ++i) {
    const float a = 20.0f * u(rng), b = 20.0f * u(rng);
    Eigen::Vector3f p;
    mapping::PointClass c;
    switch (i % 4) {
      case 0:
      case 1: p = {a, b, -0.6f + noise(rng)}; c = mapping::PointClass::Traversable; break;
      case 2: p = {a, 6.0f + noise(rng), 2.0f + 1.5f * u(rng)}; c = mapping::PointClass::Vertical; break;
      default: p = {a, b, 0.5f * u(rng)}; c = static_cast<mapping::PointClass>(i % mapping::kPointClassCount); break;
    }
    // A quantised variance, as the mapper's Kalman filter gives after a few updates; 0 = unknown.
    const float var = i % 7 == 0 ? 0.0f : 1e-4f * static_cast<float>(1 + (i % 23));
    n.local_map.push(p, c, var);
  }
  for (std::size_t i = 0; i < raw_points; ++i) n.raw_points.emplace_back(30 * u(rng), 30 * u(rng), 2 * u(rng));
  return n;
}

inline mapping::TopometricMap make_map(std::size_t nodes, std::size_t points, std::size_t raw_points = 0) {
  mapping::TopometricMap m;
  m.metadata.extrinsic.topRightCorner<3, 1>() = Eigen::Vector3d(0.1, 1.0 / 3.0, 0.7234567891234567);
  m.metadata.extrinsic.topLeftCorner<3, 3>() = Eigen::AngleAxisd(0.01, Eigen::Vector3d::UnitY()).toRotationMatrix();
  m.metadata.icp_config = "icp:\n  max_iterations: 30\n  trim_ratio: 0.9\n";
  m.metadata.elevation_config = "elevation:\n  cell_size: 0.1\n";
  m.metadata.teach_date = "2026-12-14T10:31:00Z";
  m.metadata.tnr_version = "0.1.0";
  m.metadata.source_captures = {"pcap://teach.pcap", "candump://teach.log"};
  m.metadata.extra["operator"] = "test";
  for (std::uint32_t i = 0; i < nodes; ++i) m.nodes.push_back(make_map_node(i, points + i, raw_points));
  for (std::uint32_t i = 0; i + 1 < nodes; ++i) {
    mapping::MapEdge e;
    e.from = i;
    e.to = i + 1;
    e.T_from_to = m.nodes[i].pose.inverse() * m.nodes[i + 1].pose;
    for (int r = 0; r < 6; ++r)
      for (int c = 0; c < 6; ++c) e.covariance(r, c) = r == c ? 1e-4 * (r + 1) : 1e-7 * (r - c) * (r - c) / 3.0;
    m.edges.push_back(e);
  }
  return m;
}

// Bit-for-bit equality of two arrays of trivially copyable values.
template <class A, class B>
bool same_bits(const A& a, const B& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(a[0])) == 0);
}

}  // namespace tnr::test
