#pragma once
// Roll, pitch, yaw of a rotation as groundtruth.csv and TRAJ.csv write them: x-y-z fixed axes,
// R = Rz(yaw) Ry(pitch) Rx(roll) (the simulator's pose_from_xyzrpy inverted).
#include <Eigen/Core>
#include <algorithm>
#include <cmath>

namespace tnr::tools {

inline Eigen::Vector3d rpy_of(const Eigen::Matrix3d& R) {
  const double pitch = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
  return {std::atan2(R(2, 1), R(2, 2)), pitch, std::atan2(R(1, 0), R(0, 0))};
}

}  // namespace tnr::tools
