// Odometry against the closed form: a straight line, a turn in place and an arc. The arc
// integration is exact for constant-curvature motion, so even coarse steps must agree.
#include <gtest/gtest.h>

#include <cmath>

#include <Eigen/Eigenvalues>

#include "tnr/drivers/wheel_odometry.hpp"

using namespace tnr::drivers;

namespace {
const BaseGeometry kGeometry{0.1625, 0.562, 1.75};
}

TEST(WheelOdometry, StraightLine) {
  WheelOdometry o(kGeometry, {});
  for (int i = 0; i < 100; ++i) o.integrate(0.01, 0.01, i * 0.02);
  EXPECT_NEAR(o.pose().x, 1.0, 1e-12);
  EXPECT_NEAR(o.pose().y, 0.0, 1e-12);
  EXPECT_NEAR(o.pose().yaw, 0.0, 1e-12);
  EXPECT_EQ(o.updates(), 100u);
  EXPECT_NEAR(o.distance_m(), 1.0, 1e-12);
}

TEST(WheelOdometry, TurnInPlace) {
  WheelOdometry o(kGeometry, {});
  const double b = kGeometry.effective_track();
  const double side = 0.25 * M_PI * b;  // each side rolls a quarter of the circle of diameter B: 90 deg
  o.integrate(-side / 2, side / 2, 1.0);
  o.integrate(-side / 2, side / 2, 2.0);
  EXPECT_NEAR(o.pose().x, 0.0, 1e-12);
  EXPECT_NEAR(o.pose().y, 0.0, 1e-12);
  EXPECT_NEAR(o.pose().yaw, M_PI / 2, 1e-12);
}

TEST(WheelOdometry, ArcMatchesTheCircleForAnyStepSize) {
  const double b = kGeometry.effective_track();
  const double radius = 2.0;  // of the base centre
  const double theta = 2.5;   // rad of arc
  const double dl = (radius - b / 2) * theta, dr = (radius + b / 2) * theta;
  for (int steps : {1, 3, 50}) {
    WheelOdometry o(kGeometry, {});
    for (int i = 0; i < steps; ++i) o.integrate(dl / steps, dr / steps, i);
    EXPECT_NEAR(o.pose().x, radius * std::sin(theta), 1e-12) << steps;
    EXPECT_NEAR(o.pose().y, radius * (1 - std::cos(theta)), 1e-12) << steps;
    EXPECT_NEAR(o.pose().yaw, theta, 1e-12) << steps;
  }
}

TEST(WheelOdometry, CovarianceGrowsWithDistanceOnly) {
  WheelOdometry o(kGeometry, {0.01});
  o.integrate(0, 0, 0);
  EXPECT_EQ(o.covariance().norm(), 0.0);
  double previous = 0;
  for (int i = 0; i < 50; ++i) {
    o.integrate(0.05, 0.052, i);
    const double trace = o.covariance().trace();
    EXPECT_GT(trace, previous);
    previous = trace;
  }
  // Symmetric, positive semi-definite.
  EXPECT_NEAR((o.covariance() - o.covariance().transpose()).norm(), 0.0, 1e-15);
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(o.covariance());
  EXPECT_GE(es.eigenvalues().minCoeff(), -1e-15);
  // Lateral uncertainty grows faster than linearly on a long straight (heading error).
  WheelOdometry a(kGeometry, {0.01}), c(kGeometry, {0.01});
  for (int i = 0; i < 100; ++i) a.integrate(0.01, 0.01, i);
  for (int i = 0; i < 200; ++i) c.integrate(0.01, 0.01, i);
  EXPECT_GT(c.covariance()(1, 1), 2.0 * a.covariance()(1, 1));
}
