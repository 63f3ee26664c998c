#pragma once
// From a de-skewed scan to the classified, downsampled cloud that the ICP matches and a node
// keeps as its local map: the scan is fused into a rolling extended elevation map (seed 002,
// Section 3) at its pose, the touched cells are classified, every point is tagged with its
// cell's class (the classes of eq. 4), and a voxel grid keeps one point per (voxel, class).
// Teach and repeat run the same builder, so a scan and the local map it is matched against
// are prepared the same way. Fixed memory: everything is sized by the constructor.
#include <Eigen/Geometry>
#include <cstddef>
#include <span>

#include "tnr/localisation/voxel_grid.hpp"
#include "tnr/mapping/elevation_map.hpp"
#include "tnr/mapping/feature_cloud.hpp"

namespace tnr::loc {

struct LocalMapConfig {
  double voxel_m = 0.15;         // the downsampling voxel of local maps and scans
  bool classify = true;          // false: every point Unknown (the unclassified variant)
  double max_range_m = 60.0;     // points farther are dropped before downsampling
  std::size_t max_points = 40000;  // most points kept after downsampling
};

class LocalMapBuilder {
 public:
  LocalMapBuilder(const LocalMapConfig& config, const mapping::ElevationMapConfig& elevation,
                  std::size_t scan_capacity);

  // `points`: one scan in the sensor frame (de-skewed); `T_world_sensor`: its pose in a
  // gravity-aligned frame (the elevation map's). Returns the cloud, in the sensor frame, valid
  // until the next call.
  const mapping::FeatureCloud& build(std::span<const Eigen::Vector3f> points,
                                     const Eigen::Isometry3d& T_world_sensor) noexcept;

  const mapping::ElevationMap& elevation() const noexcept { return elevation_; }
  const LocalMapConfig& config() const noexcept { return config_; }
  void reset() noexcept { elevation_.clear(); }

 private:
  LocalMapConfig config_;
  mapping::ElevationMap elevation_;
  mapping::FeatureCloud labelled_, out_;
  VoxelGrid voxels_;
};

}  // namespace tnr::loc
