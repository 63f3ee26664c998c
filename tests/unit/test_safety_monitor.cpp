// SafetyMonitor: each stop rule of the closed-loop repeat on its own, the resume rule, and the
// latching ones (a base fault, the operator), judged at 50 Hz on a fake clock.
#include <gtest/gtest.h>

#include "runtime/safety_monitor.hpp"

namespace {

using tnr::runtime::SafetyConfig;
using tnr::runtime::SafetyInputs;
using tnr::runtime::SafetyMonitor;
using tnr::runtime::StopReason;

// All clear at time t: lidar heard just now, on the path, nothing ahead.
SafetyInputs clear(double t) {
  SafetyInputs in;
  in.now_s = t;
  in.last_lidar_packet_s = t;
  in.planned_speed_m_s = 0.8;
  in.speed_m_s = 0.8;
  return in;
}

// Runs `rule` from t = 1 s to 2 s, then all clear; returns the monitor after 5 s.
template <class Rule>
SafetyMonitor run(Rule rule, double& first_stop_s, double& resumed_s) {
  SafetyMonitor m(SafetyConfig{}, 0.75, 2.0, 16);
  first_stop_s = resumed_s = -1;
  bool was_driving = true;
  for (int k = 0; k <= 250; ++k) {
    const double t = k * 0.02;
    SafetyInputs in = clear(t);
    if (t >= 1.0 && t < 2.0) rule(in);
    const bool drive = m.update(in);
    if (!drive && first_stop_s < 0) first_stop_s = t;
    if (drive && !was_driving && resumed_s < 0) resumed_s = t;
    was_driving = drive;
  }
  return m;
}

void expect_one_stop(const SafetyMonitor& m, StopReason reason, double first, double resumed) {
  ASSERT_EQ(m.stops().size(), 1u);
  EXPECT_EQ(m.stops()[0].reason, reason) << to_string(m.stops()[0].reason);
  EXPECT_NEAR(first, 1.0, 1e-9);
  // Resumed once the cause has been gone for resume_after_s (1 s).
  EXPECT_NEAR(resumed, 3.0, 0.021);
  EXPECT_NEAR(m.stops()[0].duration_s, 2.0, 0.021);
}

TEST(SafetyMonitor, LostStopsAtOnceAndResumesASecondAfterRelocalising) {
  double first, resumed;
  const auto m = run([](SafetyInputs& in) { in.lost = true; }, first, resumed);
  expect_one_stop(m, StopReason::Lost, first, resumed);
}

TEST(SafetyMonitor, ASilentLidarStopsAfterTwoHundredMilliseconds) {
  double first = -1;
  SafetyMonitor m(SafetyConfig{}, 0.75, 2.0, 16);
  double heard = 0;
  for (int k = 0; k <= 100; ++k) {
    const double t = k * 0.02;
    SafetyInputs in = clear(t);
    if (t < 1.0) heard = t;
    in.last_lidar_packet_s = heard;
    if (!m.update(in)) {
      first = t;
      break;
    }
  }
  EXPECT_NEAR(first, 0.98 + 0.2 + 0.02, 1e-6);  // the first period more than 0.2 s after the last packet
  ASSERT_EQ(m.stops().size(), 1u);
  EXPECT_EQ(m.stops()[0].reason, StopReason::LidarSilent);
}

TEST(SafetyMonitor, OffThePathBeyondTheMapsToleranceStops) {
  double first, resumed;
  const auto m = run([](SafetyInputs& in) { in.cross_track_m = -0.8; }, first, resumed);
  expect_one_stop(m, StopReason::OffPath, first, resumed);
  double f2, r2;
  const auto inside = run([](SafetyInputs& in) { in.cross_track_m = 0.7; }, f2, r2);
  EXPECT_TRUE(inside.stops().empty());
}

TEST(SafetyMonitor, ANodesEnvelopeCorridorReplacesTheToleranceOnEachSideApart) {
  // The node's corridor: 1.0 m left, 0.3 m right (the map's tolerance is 0.75 m either side).
  const auto in_corridor = [](double cross) {
    return [cross](SafetyInputs& in) {
      in.cross_track_m = cross;
      in.off_path_left_m = 1.0;
      in.off_path_right_m = 0.3;
    };
  };
  double first, resumed;
  const auto right = run(in_corridor(-0.4), first, resumed);  // inside the tolerance, outside the corridor
  expect_one_stop(right, StopReason::OffPath, first, resumed);
  EXPECT_TRUE(run(in_corridor(0.9), first, resumed).stops().empty());  // outside the tolerance, inside the corridor
  EXPECT_EQ(run(in_corridor(1.05), first, resumed).stops().size(), 1u);
  EXPECT_TRUE(run(in_corridor(-0.25), first, resumed).stops().empty());
}

TEST(SafetyMonitor, AnObstacleInsideTheStoppingDistanceStopsAndOneBeyondItDoesNot) {
  const SafetyMonitor probe(SafetyConfig{}, 0.75, 2.0, 1);
  // 0.8 m/s, 2 m/s^2: 0.16 m braking + 0.12 m reaction + 0.5 m margin.
  EXPECT_NEAR(probe.stopping_distance_m(0.8), 0.78, 1e-9);
  double first, resumed;
  const auto m = run([](SafetyInputs& in) { in.obstacle_distance_m = 0.7; }, first, resumed);
  expect_one_stop(m, StopReason::Obstacle, first, resumed);
  double f2, r2;
  const auto far = run([](SafetyInputs& in) { in.obstacle_distance_m = 0.9; }, f2, r2);
  EXPECT_TRUE(far.stops().empty());
}

TEST(SafetyMonitor, ARobotStandingBeforeAnObstacleDoesNotResumeTowardsIt) {
  SafetyMonitor m(SafetyConfig{}, 0.75, 2.0, 4);
  SafetyInputs in = clear(0);
  in.obstacle_distance_m = 0.6;
  EXPECT_FALSE(m.update(in));
  for (int k = 1; k < 200; ++k) {
    in = clear(k * 0.02);
    in.speed_m_s = 0;              // stopped now...
    in.obstacle_distance_m = 0.6;  // ...0.6 m from it: beyond the margin at rest, inside it at 0.8 m/s
    EXPECT_FALSE(m.update(in)) << k;
  }
}

TEST(SafetyMonitor, ABaseFaultLatchesAndNeverResumes) {
  double first, resumed;
  const auto m = run([](SafetyInputs& in) { in.base_fault = true; }, first, resumed);
  EXPECT_NEAR(first, 1.0, 1e-9);
  EXPECT_LT(resumed, 0);
  EXPECT_TRUE(m.latched());
  ASSERT_EQ(m.stops().size(), 1u);
  EXPECT_EQ(m.stops()[0].reason, StopReason::BaseFault);
  EXPECT_LT(m.stops()[0].duration_s, 0);  // still stopped
}

TEST(SafetyMonitor, TheOperatorStopLatchesToo) {
  double first, resumed;
  const auto m = run([](SafetyInputs& in) { in.operator_stop = true; }, first, resumed);
  EXPECT_TRUE(m.latched());
  EXPECT_LT(resumed, 0);
  EXPECT_EQ(m.stops()[0].reason, StopReason::Operator);
}

TEST(SafetyMonitor, ACauseThatReturnsBeforeTheResumeTimeRestartsTheWait) {
  SafetyMonitor m(SafetyConfig{}, 0.75, 2.0, 4);
  double resumed = -1;
  for (int k = 0; k <= 300; ++k) {
    const double t = k * 0.02;
    SafetyInputs in = clear(t);
    in.lost = (t >= 1.0 && t < 1.5) || (t >= 2.0 && t < 2.2);  // back for 0.5 s, then lost again
    if (m.update(in) && t > 1.0 && resumed < 0) resumed = t;
  }
  EXPECT_NEAR(resumed, 3.2, 0.021);
  ASSERT_EQ(m.stops().size(), 1u);  // one stop, not two
}

TEST(SafetyMonitor, SeveralCausesAreOneStopNamedByTheFirstAndAllRecorded) {
  SafetyMonitor m(SafetyConfig{}, 0.75, 2.0, 4);
  SafetyInputs in = clear(0);
  in.lost = true;
  in.cross_track_m = 1.0;
  m.update(in);
  ASSERT_EQ(m.stops().size(), 1u);
  EXPECT_EQ(m.stops()[0].reason, StopReason::Lost);
  EXPECT_EQ(m.stops()[0].causes, bit(StopReason::Lost) | bit(StopReason::OffPath));
}

TEST(SafetyMonitor, StopsBeyondItsCapacityAreCountedNotStored) {
  SafetyMonitor m(SafetyConfig{}, 0.75, 2.0, 2);
  double t = 0;
  for (int stop = 0; stop < 3; ++stop) {
    SafetyInputs in = clear(t);
    in.lost = true;
    m.update(in);
    for (int k = 0; k < 60; ++k) m.update(clear(t += 0.02));
  }
  EXPECT_EQ(m.stops().size(), 2u);
  EXPECT_EQ(m.stops_not_recorded(), 1u);
}

}  // namespace
