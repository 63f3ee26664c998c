#pragma once
// The obstacle rule's eyes: the nearest point of the latest scan that the extended elevation
// map (seed 002) classes as non-traversable (vertical or edge) inside the robot's corridor
// ahead. The corridor follows the reference path (the taught path at the drive's offset), as
// wide as the robot plus a margin, from the front bumper to `obstacle_horizon_m` beyond it.
//
// A point counts only between `obstacle_min_height_m` (0.15 m) above its local ground and the
// robot's height: a bridge or a branch overhead (seed 002's gap class, and anything above the
// robot) is not an obstacle, and neither is ground seen in a cell that was once vertical, nor
// a ramp's surface rising ahead. The local ground is the scan's own lowest return within
// `ground_radius_m` of the point (ScanGround: the floor round a box's foot, a ramp's surface),
// but never higher above the robot's plane than a `max_ground_slope_deg` (15 deg) slope rises
// over the distance ahead: a deck or a box top with no return under it is not the ground.
// The elevation map keeps every height it fused (the height spread that makes a cell vertical
// never decays), so a cell an obstacle left stays "vertical"; the scan's own point heights say
// whether anything stands there now.
#include <Eigen/Geometry>
#include <cstddef>
#include <limits>
#include <optional>
#include <span>

#include "runtime/drive_config.hpp"
#include "tnr/localisation/taught_path.hpp"
#include "runtime/scan_ground.hpp"
#include "tnr/mapping/elevation_map.hpp"
#include "tnr/mapping/feature_cloud.hpp"

namespace tnr::runtime {

struct CorridorQuery {
  Eigen::Isometry3d T_map_sensor = Eigen::Isometry3d::Identity();  // the scan's pose
  Eigen::Isometry3d base_from_sensor = Eigen::Isometry3d::Identity();
  double along_m = 0;         // the robot's along-track
  double offset_m = 0;        // the reference's lateral offset
  double robot_height_m = 0.8;
};

struct ObstacleAhead {
  double distance_m = std::numeric_limits<double>::infinity();  // front bumper -> nearest point, along the path
  std::size_t points = 0;                                       // in the corridor
  Eigen::Vector2d nearest_xy = Eigen::Vector2d::Zero();         // map frame
};

class ObstacleCorridor {
 public:
  // Sizes the ground grid for the box ahead (front + horizon, and as wide) once.
  explicit ObstacleCorridor(const SafetyConfig& config);
  // `cloud`: a scan's classified points in the sensor frame.
  ObstacleAhead ahead(const mapping::FeatureCloud& cloud, const CorridorQuery& query, const loc::TaughtPath& path) noexcept;
  // The same over a scan's raw points (sensor frame), each classed by `map`'s cell only once it
  // lies in the box ahead: the runtime's form (labelling all ~60k points of a scan first cost
  // 5-7 ms of the scan's 20 ms budget).
  ObstacleAhead ahead(std::span<const Eigen::Vector3f> points_sensor, const mapping::ElevationMap& map,
                      const CorridorQuery& query, const loc::TaughtPath& path) noexcept;

 private:
  template <class ClassOf>
  ObstacleAhead scan(std::span<const Eigen::Vector3f> points, ClassOf class_of, const CorridorQuery& q,
                     const loc::TaughtPath& path) noexcept;
  SafetyConfig config_;
  double slope_;  // tan(max_ground_slope_deg)
  ScanGround ground_;
};

}  // namespace tnr::runtime
