#pragma once
// The real HDL-32E pair (tests/data/koide3-fast_gicp) as ICP input, loaded once per executable.
#include <Eigen/Geometry>
#include <cmath>
#include <string>

#include "test_support.hpp"
#include "tnr/cloud_files.hpp"
#include "tnr/localisation/voxel_grid.hpp"
#include "tnr/mapping/feature_cloud.hpp"

namespace tnr::test {

struct RealPair {
  mapping::FeatureCloud target, source;  // 0.25 m voxel grid, all Unknown
  Eigen::Isometry3d relative, small_gicp;  // the two published T_target_source
};

inline mapping::FeatureCloud to_feature_cloud(const std::vector<Eigen::Vector3f>& pts) {
  mapping::FeatureCloud c(pts.size());
  for (const auto& p : pts) c.push(p, mapping::PointClass::Unknown);
  return c;
}

inline mapping::FeatureCloud voxelised(const mapping::FeatureCloud& in, double voxel) {
  loc::VoxelGrid grid(in.size());
  mapping::FeatureCloud out(in.size());
  grid.downsample(in, voxel, out);
  return out;
}

inline const RealPair& real_pair() {
  static const RealPair pair = [] {
    RealPair p;
    const auto t = tools::read_cloud(data_path("koide3-fast_gicp/251370668.pcd").string());
    const auto s = tools::read_cloud(data_path("koide3-fast_gicp/251371071.pcd").string());
    p.target = voxelised(to_feature_cloud(t.points), 0.25);
    p.source = voxelised(to_feature_cloud(s.points), 0.25);
    p.relative = Eigen::Isometry3d(tools::read_transform(data_path("koide3-fast_gicp/relative.txt").string()).T);
    p.small_gicp =
        Eigen::Isometry3d(tools::read_transform(data_path("koide3-fast_gicp/small_gicp_T_target_source.txt").string()).T);
    return p;
  }();
  return pair;
}

// Translation (m) and rotation (rad) between two transforms.
inline double translation_error(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return (a.inverse() * b).translation().norm();
}
inline double rotation_error(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return Eigen::AngleAxisd((a.inverse() * b).rotation()).angle();
}

}  // namespace tnr::test
