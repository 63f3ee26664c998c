#include <gtest/gtest.h>

#include <cmath>

#include "tnr/drivers/base_kinematics.hpp"

using namespace tnr::drivers;

TEST(BaseKinematics, WheelSpeedsFollowTheEffectiveTrack) {
  const BaseGeometry g{0.1625, 0.562, 1.75};
  const auto straight = wheel_speeds_for(1.0, 0.0, g);
  for (double s : straight) EXPECT_NEAR(s, 1.0 / 0.1625, 1e-12);
  const auto spin = wheel_speeds_for(0.0, 1.0, g);  // turning left: right side forward
  const double side = 0.5 * 0.562 * 1.75 / 0.1625;
  EXPECT_NEAR(spin[kRearLeft], -side, 1e-12);
  EXPECT_NEAR(spin[kFrontLeft], -side, 1e-12);
  EXPECT_NEAR(spin[kFrontRight], side, 1e-12);
  EXPECT_NEAR(spin[kRearRight], side, 1e-12);
  double v = 0, w = 0;
  const auto arc = wheel_speeds_for(0.7, -0.3, g);
  body_twist_from(arc[kFrontLeft], arc[kFrontRight], g, v, w);
  EXPECT_NEAR(v, 0.7, 1e-12);
  EXPECT_NEAR(w, -0.3, 1e-12);
}

TEST(BaseKinematics, TheLimiterClampsSpeedAndAcceleration) {
  const BaseLimits l{2.0, 2.0, 2.0, 4.0};
  TwistLimiter t;
  ASSERT_TRUE(t.step(5.0, -5.0, 0.02, l));  // beyond both speed limits
  EXPECT_NEAR(t.v, 0.04, 1e-12);            // 2 m/s^2 x 20 ms
  EXPECT_NEAR(t.w, -0.08, 1e-12);           // 4 rad/s^2 x 20 ms
  for (int i = 0; i < 100; ++i) t.step(5.0, -5.0, 0.02, l);
  EXPECT_DOUBLE_EQ(t.v, 2.0);
  EXPECT_DOUBLE_EQ(t.w, -2.0);
  for (int i = 0; i < 10; ++i) t.step(0.0, 0.0, 0.02, l);  // decelerates within the limit too
  EXPECT_NEAR(t.v, 2.0 - 10 * 0.04, 1e-12);
  EXPECT_FALSE(t.step(std::nan(""), 0.0, 0.02, l));
  EXPECT_NEAR(t.v, 1.6, 1e-12);  // a refused step leaves it as it was
}
