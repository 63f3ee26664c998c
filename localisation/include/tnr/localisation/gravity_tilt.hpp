#pragma once
// Teach's attitude held to gravity. The ICP chain carries roll and pitch from node to node
// (the wheel odometry is planar), so their small errors add up (docs/loop_closing.md has the
// figures). The HDL-32E's own accelerometers see gravity. A scan whose specific force is gravity alone
// (its magnitude within `max_force_error` of g, the base neither turning nor changing speed
// much) turns the pose a share `gain` of the way towards it: a complementary filter, as the
// attitude filters of ground robots are, on the tilt only (the axis is horizontal, so the
// heading is untouched).
#include <Eigen/Geometry>
#include <array>
#include <cmath>

namespace tnr::loc {

struct GravityTiltConfig {
  double gain = 0.05;             // share of the tilt error corrected per scan; 0: off
  double max_force_error = 0.03;  // |f| within this share of g
  double max_turn_rate_rad_s = 0.1;
  double max_speed_change_m_s2 = 0.15;
};

struct GravityTiltInput {
  std::array<float, 3> specific_force_m_s2{};  // the scan's mean (fw::ScanInfo), sensor frame
  int imu_packets = 0;
  double turn_rate_rad_s = 0;       // of the base, from the odometry over the scan
  double speed_change_m_s2 = 0;     // likewise
};

// The rotation C (in the sensor frame) that moves T_map_sensor's tilt `gain` of the way to the
// accelerometers' (the map's z is up: node 0 is gravity-aligned): the corrected pose is
// T_map_sensor * C. The identity when the scan's force is not gravity alone; `applied` says which.
// A correction, not a corrected pose: composed on the right of the node-relative pose, it needs
// no inverse of a pose (Isometry3d::inverse() assumes an exact rotation; fed back node after
// node, its rounding would grow).
inline Eigen::Matrix3d gravity_correction(const Eigen::Matrix3d& R_map_sensor, const GravityTiltInput& in,
                                          const GravityTiltConfig& c, bool* applied = nullptr) noexcept {
  if (applied) *applied = false;
  constexpr double kG = 9.80665;
  const Eigen::Vector3d f(in.specific_force_m_s2[0], in.specific_force_m_s2[1], in.specific_force_m_s2[2]);
  if (!(c.gain > 0) || in.imu_packets == 0 || !f.allFinite() || std::abs(f.norm() / kG - 1.0) > c.max_force_error ||
      std::abs(in.turn_rate_rad_s) > c.max_turn_rate_rad_s || std::abs(in.speed_change_m_s2) > c.max_speed_change_m_s2)
    return Eigen::Matrix3d::Identity();
  const Eigen::Vector3d measured = f.normalized();                                   // up, as the sensor feels it
  const Eigen::Vector3d predicted = R_map_sensor.transpose() * Eigen::Vector3d::UnitZ();  // up, as the pose says
  // (R C)^T z = measured when C turns `measured` onto `predicted`: here a share of the way.
  const Eigen::Vector3d axis = measured.cross(predicted);
  const double s = axis.norm();
  if (s < 1e-12) return Eigen::Matrix3d::Identity();
  if (applied) *applied = true;
  return Eigen::AngleAxisd(std::atan2(s, measured.dot(predicted)) * c.gain, axis / s).toRotationMatrix();
}

}  // namespace tnr::loc
