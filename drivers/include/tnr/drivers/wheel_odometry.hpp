#pragma once
// Wheel odometry of a differential-drive base, integrated exactly over each interval: between
// two updates each side travelled an arc (ds_l, ds_r), so the base moved along a circular arc
// of length ds = (ds_l + ds_r)/2 turning by dtheta = (ds_r - ds_l)/B, which is
//   dx = ds sinc(dtheta/2) cos(theta + dtheta/2),  dy = ds sinc(dtheta/2) sin(theta + dtheta/2).
// The covariance grows with the distance each wheel rolled (the wheel-error model of Siegwart
// & Nourbakhsh, eq. 5.9: var(ds_side) = k |ds_side|), propagated through that motion.
#include <Eigen/Core>
#include <cstdint>

#include "tnr/drivers/base_kinematics.hpp"

namespace tnr::drivers {

struct Pose2 {
  double x = 0, y = 0, yaw = 0;  // metres, radians; x forward at the start
};

struct OdometryNoise {
  double k_per_metre = 0.01;  // variance of a side's travel per metre rolled (m^2/m); skid steer slips
};

class WheelOdometry {
 public:
  WheelOdometry(const BaseGeometry& geometry, const OdometryNoise& noise) : geometry_(geometry), noise_(noise) {}

  // One interval: how far the left and right sides rolled (metres) up to time `stamp_s`.
  void integrate(double ds_left_m, double ds_right_m, double stamp_s) noexcept;

  const Pose2& pose() const noexcept { return pose_; }
  const Eigen::Matrix3d& covariance() const noexcept { return covariance_; }
  double stamp_s() const noexcept { return stamp_s_; }
  std::uint64_t updates() const noexcept { return updates_; }
  double distance_m() const noexcept { return distance_; }
  void reset() noexcept;

 private:
  BaseGeometry geometry_;
  OdometryNoise noise_;
  Pose2 pose_;
  Eigen::Matrix3d covariance_ = Eigen::Matrix3d::Zero();
  double stamp_s_ = 0, distance_ = 0;
  std::uint64_t updates_ = 0;
};

}  // namespace tnr::drivers
