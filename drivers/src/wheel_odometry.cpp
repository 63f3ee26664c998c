#include "tnr/drivers/wheel_odometry.hpp"

#include <cmath>

namespace tnr::drivers {
namespace {

// sin(x)/x and its derivative, accurate near 0.
double sinc(double x) noexcept { return std::abs(x) < 1e-6 ? 1.0 - x * x / 6.0 : std::sin(x) / x; }
double dsinc(double x) noexcept {
  return std::abs(x) < 1e-4 ? -x / 3.0 : (x * std::cos(x) - std::sin(x)) / (x * x);
}
double wrap(double a) noexcept { return std::remainder(a, 2.0 * M_PI); }

}  // namespace

void WheelOdometry::integrate(double ds_l, double ds_r, double stamp_s) noexcept {
  const double b = geometry_.effective_track();
  const double ds = 0.5 * (ds_l + ds_r);
  const double dth = (ds_r - ds_l) / b;
  const double h = 0.5 * dth;
  const double heading = pose_.yaw + h;
  const double chord = ds * sinc(h);  // the straight line from start to end of the arc
  const double c = std::cos(heading), s = std::sin(heading);

  // Jacobians of the new pose w.r.t. the old pose (F) and the side travels (G).
  Eigen::Matrix3d F = Eigen::Matrix3d::Identity();
  F(0, 2) = -chord * s;
  F(1, 2) = chord * c;
  // d(chord)/d(ds_side) and d(heading)/d(ds_side): ds and h both depend on each side.
  const double dh_dl = -0.5 / b, dh_dr = 0.5 / b;
  const double dchord_dl = 0.5 * sinc(h) + ds * dsinc(h) * dh_dl;
  const double dchord_dr = 0.5 * sinc(h) + ds * dsinc(h) * dh_dr;
  Eigen::Matrix<double, 3, 2> G;
  G << dchord_dl * c - chord * s * dh_dl, dchord_dr * c - chord * s * dh_dr,
       dchord_dl * s + chord * c * dh_dl, dchord_dr * s + chord * c * dh_dr,
       -1.0 / b, 1.0 / b;
  const Eigen::Matrix2d Q = Eigen::Vector2d(noise_.k_per_metre * std::abs(ds_l), noise_.k_per_metre * std::abs(ds_r))
                                .asDiagonal();
  covariance_ = F * covariance_ * F.transpose() + G * Q * G.transpose();

  pose_.x += chord * c;
  pose_.y += chord * s;
  pose_.yaw = wrap(pose_.yaw + dth);
  stamp_s_ = stamp_s;
  distance_ += std::abs(ds);
  ++updates_;
}

void WheelOdometry::reset() noexcept {
  pose_ = {};
  covariance_.setZero();
  stamp_s_ = distance_ = 0;
  updates_ = 0;
}

}  // namespace tnr::drivers
