#include "tnr/localisation/local_map_builder.hpp"

namespace tnr::loc {

LocalMapBuilder::LocalMapBuilder(const LocalMapConfig& config, const mapping::ElevationMapConfig& elevation,
                                 std::size_t scan_capacity)
    : config_(config), elevation_(elevation), labelled_(scan_capacity), out_(config.max_points), voxels_(scan_capacity) {}

const mapping::FeatureCloud& LocalMapBuilder::build(std::span<const Eigen::Vector3f> points,
                                                    const Eigen::Isometry3d& T_world_sensor) noexcept {
  labelled_.clear();
  if (config_.classify) {
    elevation_.move_to(T_world_sensor.translation().head<2>());
    elevation_.insert(points, T_world_sensor);
    elevation_.classify();
    elevation_.label_points(points, T_world_sensor, labelled_);
  } else {
    for (const Eigen::Vector3f& p : points)
      if (!labelled_.push(p, mapping::PointClass::Unknown)) break;
  }
  // Far points are few, noisy and badly sampled: they would dominate neither the fit nor the
  // footprint, but they cost kd-tree depth and bytes per node.
  const float r2 = static_cast<float>(config_.max_range_m * config_.max_range_m);
  std::size_t kept = 0;
  auto pts = labelled_.points();
  auto cls = labelled_.classes();
  auto var = labelled_.variances();
  for (std::size_t i = 0; i < labelled_.size(); ++i) {
    if (pts[i].squaredNorm() > r2) continue;
    pts[kept] = pts[i];
    cls[kept] = cls[i];
    var[kept] = var[i];
    ++kept;
  }
  labelled_.truncate(kept);
  voxels_.downsample(labelled_, config_.voxel_m, out_);
  return out_;
}

}  // namespace tnr::loc
