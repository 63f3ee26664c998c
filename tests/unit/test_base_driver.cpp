// The base driver on a fake clock: commands to demand frames, limits, the watchdogs, fault
// latching and resume rules, odometry from the controllers' feedback, bad frames.
#include <gtest/gtest.h>

#include <cmath>

#include "alloc_counter.hpp"
#include "tnr/drivers/base_driver.hpp"
#include "tnr/firmware_iface/can_error.hpp"
#include "tnr/firmware_iface/lynx.hpp"

using namespace tnr::drivers;
namespace lynx = tnr::fw::lynx;
using tnr::fw::can::Frame;

namespace {

class DriverTest : public ::testing::Test {
 protected:
  BaseDriverConfig config;
  std::array<Frame, BaseDriver::kMaxFramesPerTick> out{};
  std::array<double, 4> travel{};  // forward sense, rad

  // All four nodes report feedback (travel advanced by the given wheel speeds over dt).
  void feedback(BaseDriver& d, double now, double left_rad_s = 0, double right_rad_s = 0, double dt = 0.02,
                int silent = -1) {
    for (std::size_t i = 0; i < 4; ++i) {
      travel[i] += (i < 2 ? left_rad_s : right_rad_s) * dt;
      if (static_cast<int>(i) == silent) continue;
      const double dir = config.directions[i];
      d.on_frame(lynx::encode_feedback(config.nodes[i], lynx::FeedbackIndex::Velocity,
                                       static_cast<float>((i < 2 ? left_rad_s : right_rad_s) * dir)),
                 now);
      d.on_frame(lynx::encode_feedback(config.nodes[i], lynx::FeedbackIndex::Travel, static_cast<float>(travel[i] * dir)), now);
    }
  }
  // The forward wheel demand (rad/s) a tick sent to wheel i.
  std::array<double, 4> demands(std::size_t n) {
    std::array<double, 4> d{};
    for (std::size_t k = 0; k < n; ++k) {
      lynx::Decoded m;
      if (lynx::decode(out[k], m) != lynx::DecodeStatus::Ok || m.message != lynx::Message::VelocityDemand) continue;
      for (std::size_t i = 0; i < 4; ++i)
        if (config.nodes[i] == m.node) d[i] = m.value * config.directions[i];
    }
    return d;
  }
  // Runs `seconds` of 50 Hz control with feedback, commanding (v, w) each tick.
  void run(BaseDriver& d, double& now, double seconds, double v, double w, int silent = -1) {
    for (double end = now + seconds; now < end - 1e-9; now += 0.02) {
      const auto& dem = demands(d.tick(now, out));
      feedback(d, now, dem[kFrontLeft], dem[kFrontRight], 0.02, silent);
      if (std::isfinite(v)) d.command(v, w, now);
    }
  }
};

TEST_F(DriverTest, ResumeNeedsFeedbackFromEveryNode) {
  BaseDriver d(config);
  EXPECT_EQ(d.status().state, BaseState::Stopped);
  EXPECT_EQ(d.resume(0.0), ResumeStatus::FaultPresent);
  EXPECT_TRUE(d.status().faults & kFaultFeedbackLost);
  feedback(d, 0.01, 0, 0, 0, /*silent=*/2);
  EXPECT_EQ(d.resume(0.01), ResumeStatus::FaultPresent);
  feedback(d, 0.02);
  EXPECT_EQ(d.resume(0.02), ResumeStatus::Running);
  EXPECT_EQ(d.status().faults, kFaultNone);
}

TEST_F(DriverTest, CommandsBecomeRampedWheelDemandsInEachControllersSense) {
  BaseDriver d(config);
  feedback(d, 0.0);
  ASSERT_EQ(d.resume(0.0), ResumeStatus::Running);
  double now = 0.0;
  ASSERT_EQ(d.command(1.0, 0.0, now), CommandStatus::Accepted);
  const std::size_t n = d.tick(now + 0.02, out);  // first tick after the command: dt = 0 (first tick ever)
  ASSERT_GE(n, 4u);
  // Raw values: nodes 103/104 (right side) turn the other way round.
  lynx::Decoded m;
  ASSERT_EQ(lynx::decode(out[2], m), lynx::DecodeStatus::Ok);
  EXPECT_EQ(m.node, 103);
  now = 0.02;
  run(d, now, 0.1, 1.0, 0.0);  // ticks at 20 ms (dt 0: same time as the last), 40, 60, 80, 100 ms
  EXPECT_NEAR(d.demanded_v(), 0.16, 1e-9);  // 4 steps of 20 ms at 2 m/s^2
  const auto dem = demands(d.tick(now, out));
  EXPECT_NEAR(dem[kRearLeft], 0.2 / config.geometry.wheel_radius_m, 1e-5);
  EXPECT_NEAR(dem[kRearRight], 0.2 / config.geometry.wheel_radius_m, 1e-5);
  ASSERT_EQ(lynx::decode(out[3], m), lynx::DecodeStatus::Ok);
  EXPECT_LT(m.value, 0.0f);  // node 104 is mounted reversed: forward is a negative value
}

TEST_F(DriverTest, RefusesNonFiniteAndOutOfRangeCommands) {
  BaseDriver d(config);
  EXPECT_EQ(d.command(std::nan(""), 0, 0), CommandStatus::NotFinite);
  EXPECT_EQ(d.command(0, INFINITY, 0), CommandStatus::NotFinite);
  EXPECT_EQ(d.command(2.5, 0, 0), CommandStatus::OutOfRange);
  EXPECT_EQ(d.command(0, -2.01, 0), CommandStatus::OutOfRange);
  EXPECT_EQ(d.command(2.0, -2.0, 0), CommandStatus::Accepted);
}

TEST_F(DriverTest, NoCommandFor250msZeroesTheDemandsUntilTheNextCommand) {
  BaseDriver d(config);
  feedback(d, 0.0);
  ASSERT_EQ(d.resume(0.0), ResumeStatus::Running);
  double now = 0.0;
  run(d, now, 1.0, 0.5, 0.0);
  EXPECT_NEAR(d.demanded_v(), 0.5, 1e-9);
  // Upstream goes quiet: within 250 ms + one period the demands are zero.
  const double last_command = now - 0.02;
  double zero_at = -1;
  for (int k = 0; k < 20 && zero_at < 0; ++k, now += 0.02) {
    const auto dem = demands(d.tick(now, out));
    feedback(d, now, dem[kFrontLeft], dem[kFrontRight]);
    if (dem[kRearLeft] == 0.0) zero_at = now;
    else EXPECT_LE(now - last_command, 0.25 + 1e-9);  // still moving only inside the timeout
  }
  ASSERT_GT(zero_at, 0.0);
  EXPECT_LE(zero_at - last_command, 0.25 + 0.02 + 1e-9);
  EXPECT_GT(zero_at - last_command, 0.25 - 0.02);
  EXPECT_TRUE(d.status().holding);
  EXPECT_EQ(d.demanded_v(), 0.0);
  EXPECT_EQ(d.status().state, BaseState::Running);  // holding is not a fault
  run(d, now, 0.2, 0.5, 0.0);
  EXPECT_FALSE(d.status().holding);
  EXPECT_GT(d.demanded_v(), 0.0);
}

TEST_F(DriverTest, ASilentNodeFaultsWithin100msAndTheBaseStaysStopped) {
  BaseDriver d(config);
  feedback(d, 0.0);
  ASSERT_EQ(d.resume(0.0), ResumeStatus::Running);
  double now = 0.0;
  run(d, now, 0.5, 0.5, 0.0);
  run(d, now, 0.2, 0.5, 0.0, /*silent=*/1);
  EXPECT_EQ(d.status().state, BaseState::Fault);
  EXPECT_TRUE(d.status().faults & kFaultFeedbackLost);
  EXPECT_EQ(d.demanded_v(), 0.0);
  for (double s : demands(d.tick(now, out))) EXPECT_EQ(s, 0.0);
  // The node comes back: still stopped (never restarts by itself) ...
  run(d, now, 0.2, 0.5, 0.0);
  EXPECT_EQ(d.status().state, BaseState::Fault);
  EXPECT_EQ(d.demanded_v(), 0.0);
  // ... until an explicit resume.
  EXPECT_EQ(d.resume(now), ResumeStatus::Running);
  run(d, now, 0.2, 0.5, 0.0);
  EXPECT_GT(d.demanded_v(), 0.0);
}

TEST_F(DriverTest, EstopAndControllerErrorsFaultAndBlockResume) {
  BaseDriver d(config);
  feedback(d, 0.0);
  ASSERT_EQ(d.resume(0.0), ResumeStatus::Running);
  d.on_frame(lynx::encode_status_integer(102, lynx::StatusIndex::StatusFlags, lynx::kStatusFlagEstop), 0.01);
  EXPECT_TRUE(d.status().estop);
  EXPECT_EQ(d.status().state, BaseState::Fault);
  feedback(d, 0.02);
  EXPECT_EQ(d.resume(0.02), ResumeStatus::FaultPresent);
  d.on_frame(lynx::encode_status_integer(102, lynx::StatusIndex::StatusFlags, 0), 0.03);
  EXPECT_EQ(d.resume(0.03), ResumeStatus::Running);
  d.on_frame(lynx::encode_status_integer(104, lynx::StatusIndex::ErrorFlags, 0x10), 0.04);
  EXPECT_EQ(d.status().state, BaseState::Fault);
  EXPECT_TRUE(d.status().faults & kFaultController);
  EXPECT_EQ(d.resume(0.04), ResumeStatus::FaultPresent);
}

TEST_F(DriverTest, BusOffStopsSendingAndRecoversOnlyThroughRestartAndResume) {
  BaseDriver d(config);
  feedback(d, 0.0);
  ASSERT_EQ(d.resume(0.0), ResumeStatus::Running);
  d.on_frame(tnr::fw::can::make_error_frame(tnr::fw::can::kErrBusOff), 0.01);
  EXPECT_TRUE(d.status().bus_off);
  EXPECT_EQ(d.status().state, BaseState::Fault);
  EXPECT_EQ(d.tick(0.02, out), 0u);  // nothing can be sent
  feedback(d, 0.03);
  EXPECT_EQ(d.resume(0.03), ResumeStatus::FaultPresent);
  d.on_frame(tnr::fw::can::make_error_frame(tnr::fw::can::kErrRestarted), 0.5);
  EXPECT_FALSE(d.status().bus_off);
  EXPECT_EQ(d.resume(0.5), ResumeStatus::FaultPresent);  // the feedback is stale now
  feedback(d, 0.51);
  EXPECT_EQ(d.resume(0.51), ResumeStatus::Running);
  EXPECT_EQ(d.status().bus_off_events, 1u);
  EXPECT_EQ(d.status().restarts, 1u);
  EXPECT_GE(d.tick(0.52, out), 4u);
}

TEST_F(DriverTest, OdometryFollowsTheFeedback) {
  BaseDriver d(config);
  feedback(d, 0.0);
  ASSERT_EQ(d.resume(0.0), ResumeStatus::Running);
  double now = 0.0;
  run(d, now, 3.0, 0.5, 0.0);
  // 0.25 s ramp to 0.5 m/s, then 2.75 s at 0.5 m/s (feedback follows the demand exactly here).
  EXPECT_NEAR(d.odometry().pose().x, 0.5 * 3.0 - 0.5 * 0.25 * 0.5, 0.025);
  EXPECT_NEAR(d.odometry().pose().y, 0.0, 1e-6);
  EXPECT_GT(d.odometry().updates(), 140u);
}

TEST_F(DriverTest, CountsBadFramesAndIgnoresOthers) {
  BaseDriver d(config);
  Frame wrong = lynx::encode_feedback(101, lynx::FeedbackIndex::Velocity, 1.0f);
  wrong.len = 3;
  d.on_frame(wrong, 0);
  Frame unknown = lynx::encode_feedback(101, lynx::FeedbackIndex::Velocity, 1.0f);
  unknown.data[0] = 9;
  d.on_frame(unknown, 0);
  Frame other{};
  other.can_id = 0x123;  // a standard-id frame of another device
  other.len = 2;
  d.on_frame(other, 0);
  d.on_frame(lynx::encode_feedback(77, lynx::FeedbackIndex::Velocity, 1.0f), 0);  // another node
  EXPECT_EQ(d.status().wrong_length, 1u);
  EXPECT_EQ(d.status().unknown_index, 1u);
  EXPECT_EQ(d.status().ignored, 2u);
  EXPECT_FALSE(d.status().nodes[0].seen);
}

TEST_F(DriverTest, SteadyStateAllocatesNothing) {
  BaseDriver d(config);
  feedback(d, 0.0);
  ASSERT_EQ(d.resume(0.0), ResumeStatus::Running);
  double now = 0.0;
  run(d, now, 0.5, 0.4, 0.2);
  tnr::test::AllocationCounter allocations;
  run(d, now, 2.0, 0.4, 0.2);
  EXPECT_EQ(allocations.count(), 0u);
}

}  // namespace
