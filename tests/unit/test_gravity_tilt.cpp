// gravity_correction: teach's tilt held to the HDL-32E's accelerometers (gravity_tilt.hpp).
#include <gtest/gtest.h>

#include <cmath>

#include "tnr/localisation/gravity_tilt.hpp"

namespace {

using tnr::loc::gravity_correction;
using tnr::loc::GravityTiltConfig;
using tnr::loc::GravityTiltInput;

constexpr double kG = 9.80665, kDeg = M_PI / 180;

// The specific force a sensor at rest feels with orientation R in a z-up world.
GravityTiltInput at_rest(const Eigen::Matrix3d& R) {
  const Eigen::Vector3d f = R.transpose() * Eigen::Vector3d(0, 0, kG);
  GravityTiltInput in;
  in.specific_force_m_s2 = {static_cast<float>(f.x()), static_cast<float>(f.y()), static_cast<float>(f.z())};
  in.imu_packets = 20;
  return in;
}

Eigen::Matrix3d rpy(double r, double p, double y) {
  return (Eigen::AngleAxisd(y, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(p, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(r, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

double yaw_of(const Eigen::Matrix3d& R) { return std::atan2(R(1, 0), R(0, 0)); }

TEST(GravityTilt, AtFullGainThePoseTakesTheAccelerometersTiltAndKeepsItsHeading) {
  const Eigen::Matrix3d truth = rpy(2 * kDeg, -3 * kDeg, 40 * kDeg);
  const Eigen::Matrix3d drifted = rpy(0.5 * kDeg, 1 * kDeg, 40 * kDeg);  // the chain's tilt is off, its heading right
  GravityTiltConfig c;
  c.gain = 1.0;
  bool applied = false;
  const Eigen::Matrix3d R = drifted * gravity_correction(drifted, at_rest(truth), c, &applied);
  ASSERT_TRUE(applied);
  const Eigen::Vector3d up = R.transpose() * Eigen::Vector3d::UnitZ(), up_true = truth.transpose() * Eigen::Vector3d::UnitZ();
  EXPECT_LT((up - up_true).norm(), 1e-6);  // float specific force: ~1e-7
  EXPECT_NEAR(yaw_of(R), yaw_of(drifted), 0.05 * kDeg);
  EXPECT_NEAR((R.transpose() * R - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-12);  // still a rotation
}

TEST(GravityTilt, ASmallGainClosesTheTiltErrorGeometricallyScanAfterScan) {
  const Eigen::Matrix3d truth = rpy(0, 0, 0);
  Eigen::Matrix3d R = rpy(3 * kDeg, 0, 0);
  GravityTiltConfig c;  // the shipped gain, 0.05
  for (int scan = 0; scan < 45; ++scan) R = R * gravity_correction(R, at_rest(truth), c);
  const double left = std::acos(std::clamp((R.transpose() * Eigen::Vector3d::UnitZ()).z(), -1.0, 1.0));
  EXPECT_NEAR(left, 3 * kDeg * std::pow(1 - c.gain, 45), 0.01 * kDeg);  // 0.3 deg of 3 after 4.5 s at 10 Hz
}

TEST(GravityTilt, ForceThatIsNotGravityAloneOrNoImuLeavesThePoseAlone) {
  const Eigen::Matrix3d R = rpy(2 * kDeg, 0, 0);
  GravityTiltConfig c;
  bool applied = true;
  GravityTiltInput none = at_rest(Eigen::Matrix3d::Identity());
  none.imu_packets = 0;  // a capture without position packets
  EXPECT_TRUE(gravity_correction(R, none, c, &applied).isIdentity());
  EXPECT_FALSE(applied);
  GravityTiltInput braking = at_rest(Eigen::Matrix3d::Identity());
  braking.specific_force_m_s2[0] += 1.0f;  // 1 m/s^2 along x: |f| 0.5 % above g, passes the magnitude test ...
  braking.speed_change_m_s2 = -1.0;        // ... but the odometry says the base is braking
  EXPECT_TRUE(gravity_correction(R, braking, c, &applied).isIdentity());
  GravityTiltInput turning = at_rest(Eigen::Matrix3d::Identity());
  turning.turn_rate_rad_s = 0.5;  // centripetal force would tilt it
  EXPECT_TRUE(gravity_correction(R, turning, c, &applied).isIdentity());
  GravityTiltInput bump = at_rest(Eigen::Matrix3d::Identity());
  bump.specific_force_m_s2[2] *= 1.2f;  // a kerb's jolt
  EXPECT_TRUE(gravity_correction(R, bump, c, &applied).isIdentity());
  c.gain = 0;
  EXPECT_TRUE(gravity_correction(R, at_rest(Eigen::Matrix3d::Identity()), c, &applied).isIdentity());
  EXPECT_FALSE(applied);
}

}  // namespace
