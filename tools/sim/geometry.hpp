#pragma once
// Shared geometry of the simulator: rays, hits, and the trajectory that places the sensor.
#include <Eigen/Geometry>
#include <cstdint>

namespace tnr::sim {

struct Ray {
  Eigen::Vector3d origin;
  Eigen::Vector3d direction;  // unit length
};

struct Hit {
  double range = 0;         // metres along the ray
  double reflectivity = 0;  // 0..1, the surface's (drives the simulated intensity)
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  // outward, unit
  std::uint32_t surface = 0;  // index of the surface hit (for tests)
};

// Where the lidar is at a time: world <- lidar. The route simulation provides it.
class SensorTrajectory {
 public:
  virtual ~SensorTrajectory() = default;
  virtual Eigen::Isometry3d lidar_pose(double t_s) const noexcept = 0;
  virtual double start_s() const noexcept = 0;
  virtual double end_s() const noexcept = 0;
};

}  // namespace tnr::sim
