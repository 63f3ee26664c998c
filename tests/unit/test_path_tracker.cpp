// PathTracker: the closed-loop repeat's lateral law and speed, driven closed loop on a
// skid-steer model (first-order wheel response, as the base firmware model's 0.08 s) along a
// taught path with a 3 m bend and centimetres of ICP jitter on its points.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "runtime/path_tracker.hpp"

namespace {

using tnr::runtime::PathTracker;
using tnr::runtime::SpeedProfile;
using tnr::runtime::TrackerConfig;

// 5 m straight, a 90 deg left bend of radius 3 m, 5 m straight; a point every 0.2 m with
// 5 mm noise, as teach's nodes are.
std::vector<Eigen::Vector2d> bend_path(double jitter_m) {
  std::mt19937 rng(7);
  std::normal_distribution<double> n(0.0, jitter_m);
  std::vector<Eigen::Vector2d> p;
  for (double s = 0; s < 5.0; s += 0.2) p.emplace_back(s, 0);
  const double arc = 3.0 * M_PI / 2;
  for (double s = 0; s < arc; s += 0.2) p.emplace_back(5.0 + 3.0 * std::sin(s / 3.0), 3.0 - 3.0 * std::cos(s / 3.0));
  for (double s = 0; s <= 5.0; s += 0.2) p.emplace_back(8.0, 3.0 + s);
  for (std::size_t i = 1; i + 1 < p.size(); ++i) p[i] += Eigen::Vector2d(n(rng), n(rng));
  return p;
}

// The true signed offset from the noise-free bend.
double true_offset(const Eigen::Vector2d& q) {
  if (q.x() <= 5.0) return q.y();
  if (q.y() >= 3.0) return 8.0 - q.x();
  return 3.0 - (q - Eigen::Vector2d(5.0, 3.0)).norm();
}

struct Drive {
  double max_abs_error = 0, mean_abs_error = 0, end_gap = 1e9;
  bool completed = false;
  double seconds = 0;
};

// Drives from (x0, y0, yaw0) with a command function at 50 Hz; the wheels follow with 0.08 s lag.
template <class Command>
Drive drive(Command command, double x, double y, double yaw, double offset, double settle_m = 0,
            Eigen::Vector2d end = {8.0, 7.8}) {
  Drive d;
  const double dt = 0.02, tau = 0.08;
  double v = 0, w = 0, along = 0, sum = 0;
  int n = 0;
  for (int k = 0; k < 60 * 50; ++k) {
    double vc = 0, wc = 0;
    bool done = false;
    command(Eigen::Vector2d(x, y), yaw, along, vc, wc, done);
    if (done && std::abs(v) < 1e-3) {
      d.completed = true;
      break;
    }
    v += (vc - v) * (1 - std::exp(-dt / tau));
    w += (wc - w) * (1 - std::exp(-dt / tau));
    x += v * std::cos(yaw + 0.5 * w * dt) * dt;
    y += v * std::sin(yaw + 0.5 * w * dt) * dt;
    yaw += w * dt;
    d.seconds += dt;
    if (along > settle_m && along < 15.0) {
      const double e = std::abs(true_offset({x, y}) - offset);
      d.max_abs_error = std::max(d.max_abs_error, e);
      sum += e;
      ++n;
    }
  }
  d.mean_abs_error = n ? sum / n : 0;
  d.end_gap = (Eigen::Vector2d(x, y) - (end - Eigen::Vector2d(offset, 0))).norm();
  return d;
}

Drive drive_tracker(const TrackerConfig& c, double offset, double y0 = 0, double settle_m = 0, double jitter_m = 0.005) {
  const tnr::loc::TaughtPath path(bend_path(jitter_m));
  const PathTracker tracker(c, path, SpeedProfile({0.0}, {0.8}), offset);
  return drive(
      [&](const Eigen::Vector2d& p, double yaw, double& along, double& v, double& w, bool& done) {
        const auto cmd = tracker.step(p, yaw, 0, along);
        along = cmd.track.along_track;
        v = cmd.v_m_s;
        w = cmd.w_rad_s;
        done = cmd.completed;
      },
      0.0, y0, 0.0, offset, settle_m, path.points().back());
}

TEST(PathTracker, FollowsABendWithinCentimetresAndStopsAtTheEnd) {
  const Drive d = drive_tracker(TrackerConfig{}, 0.0);
  EXPECT_TRUE(d.completed);
  EXPECT_LT(d.max_abs_error, 0.03);
  EXPECT_LT(d.mean_abs_error, 0.01);
  EXPECT_LT(d.end_gap, 0.2);
}

TEST(PathTracker, HoldsALateralOffsetRoundTheBend) {
  // Seed 001's repeat passes: 0.5 m to the left, on the inside of this bend (radius 2.5 m).
  const Drive d = drive_tracker(TrackerConfig{}, 0.5, 0.0, 4.0);
  EXPECT_TRUE(d.completed);
  EXPECT_LT(d.max_abs_error, 0.05);
  EXPECT_LT(d.mean_abs_error, 0.02);
}

TEST(PathTracker, KeepsTheOffsetInsideEachNodesCorridorByItsMargin) {
  const tnr::loc::TaughtPath path(bend_path(0.0));
  PathTracker tracker(TrackerConfig{}, path, SpeedProfile({0.0}, {0.8}), 0.5);
  using tnr::runtime::NodeCorridor;
  const std::vector<NodeCorridor> corridors = {{1.0, 1.0}, {0.3, 1.0}, {0.05, 0.05}, {1.0, 0.2}};
  tracker.keep_inside(corridors, 0.1);
  EXPECT_DOUBLE_EQ(tracker.offset_at(0), 0.5);   // wide enough: as asked
  EXPECT_DOUBLE_EQ(tracker.offset_at(1), 0.2);   // 0.3 m left, 0.1 m inside it
  EXPECT_DOUBLE_EQ(tracker.offset_at(2), 0.0);   // narrower than the margin: on the path
  EXPECT_DOUBLE_EQ(tracker.offset_at(3), 0.5);   // the right side does not limit a left offset
  EXPECT_DOUBLE_EQ(tracker.offset_at(9), 0.5);   // a node the table lacks: as asked
  EXPECT_DOUBLE_EQ(tnr::runtime::reference_offset({1.0, 0.2}, -0.5, 0.1), -0.1);
  // The law uses it: at 0.5 m left on the straight, node 1 reads 0.3 m of lateral error.
  const auto on_wide = tracker.step({2.0, 0.5}, 0.0, 0, 2.0);
  const auto on_narrow = tracker.step({2.0, 0.5}, 0.0, 1, 2.0);
  EXPECT_NEAR(on_wide.lateral_error_m, 0.0, 1e-9);
  EXPECT_NEAR(on_narrow.lateral_error_m, 0.3, 1e-9);
  EXPECT_LT(on_narrow.w_rad_s, -0.5);  // turning right, towards 0.2 m
}

TEST(PathTracker, ConvergesFromHalfAMetreOffWithoutOvershootingPastTheMargin) {
  const Drive d = drive_tracker(TrackerConfig{}, 0.0, -0.5, 4.0);  // errors judged after 4 m
  EXPECT_TRUE(d.completed);
  EXPECT_LT(d.max_abs_error, 0.05);
}

TEST(PathTracker, PurePursuitCutsTheBendWhereTheCurvatureFeedForwardDoesNot) {
  // The comparison in docs/path_tracker.md: pure pursuit with a 1 m look-ahead on the same
  // path, without jitter (what is left is each law's own error).
  const tnr::loc::TaughtPath path(bend_path(0.0));
  const Drive pp = drive(
      [&](const Eigen::Vector2d& p, double yaw, double& along, double& v, double& w, bool& done) {
        const auto at = path.locate_near(p, along);
        along = at.along_track;
        const Eigen::Vector2d goal = path.point_at(along + 1.0, 0) - p;
        const double lx = std::cos(yaw) * goal.x() + std::sin(yaw) * goal.y();
        const double ly = -std::sin(yaw) * goal.x() + std::cos(yaw) * goal.y();
        v = path.length() - along < 0.15 ? 0.0 : 0.8;
        w = v * 2.0 * ly / std::max(lx * lx + ly * ly, 1e-6);
        done = v == 0.0;
      },
      0.0, 0.0, 0.0, 0.0);
  const Drive law = drive_tracker(TrackerConfig{}, 0.0, 0.0, 0.0, 0.0);
  std::printf("max |error| on the 3 m bend: pure pursuit %.1f mm, this law %.1f mm\n", 1e3 * pp.max_abs_error,
              1e3 * law.max_abs_error);
  EXPECT_GT(pp.max_abs_error, 0.02);
  EXPECT_LT(law.max_abs_error, pp.max_abs_error / 2);
}

TEST(PathTracker, SlowsForTheBendAndTheEndAndCapsAtMaxSpeed) {
  TrackerConfig c;
  c.max_speed_m_s = 0.7;
  c.max_lateral_accel_m_s2 = 0.12;  // on the 3 m bend: sqrt(0.12 x 3) = 0.6 m/s
  const tnr::loc::TaughtPath path(bend_path(0.0));
  const PathTracker tracker(c, path, SpeedProfile({0.0}, {1.5}), 0.0);
  EXPECT_NEAR(tracker.step({2.0, 0.0}, 0.0, 0, 2.0).v_m_s, 0.7, 1e-9);  // capped, not the taught 1.5
  const double on_bend = tracker.step({5.0 + 3 * std::sin(0.8), 3 - 3 * std::cos(0.8)}, 0.8, 0, 7.4).v_m_s;
  EXPECT_NEAR(on_bend, 0.6, 0.05);
  const Eigen::Vector2d end = path.points().back();
  const double near_end = tracker.step(end - Eigen::Vector2d(0, 0.5), M_PI / 2, 0, 14.0).v_m_s;  // sqrt(2 x 0.5 x 0.5)
  EXPECT_NEAR(near_end, std::sqrt(0.5), 0.03);
  EXPECT_TRUE(tracker.step(end - Eigen::Vector2d(0, 0.1), M_PI / 2, 0, 14.5).completed);
}

TEST(PathTracker, FollowsTheTaughtSpeedProfileAboveTheMinimum) {
  const tnr::loc::TaughtPath path(bend_path(0.0));
  const PathTracker tracker(TrackerConfig{}, path, SpeedProfile({0.0, 3.0}, {0.05, 0.5}), 0.0);
  EXPECT_NEAR(tracker.step({1.0, 0.0}, 0.0, 0, 1.0).v_m_s, 0.2, 1e-9);  // taught creeping: the minimum
  EXPECT_NEAR(tracker.step({4.0, 0.0}, 0.0, 0, 4.0).v_m_s, 0.5, 1e-9);
}

TEST(PathTracker, TheEndOfALapWithLapsStillToDriveIsNeitherBrakedForNorTheEnd) {
  TrackerConfig c;
  c.max_speed_m_s = 0.7;
  const tnr::loc::TaughtPath path(bend_path(0.0));
  const PathTracker tracker(c, path, SpeedProfile({0.0}, {1.5}), 0.0);
  const Eigen::Vector2d end = path.points().back();
  const auto last_lap = tracker.step(end - Eigen::Vector2d(0, 0.1), M_PI / 2, 0, 14.5);
  const auto more = tracker.step(end - Eigen::Vector2d(0, 0.1), M_PI / 2, 0, 14.5, 2);
  EXPECT_TRUE(last_lap.completed);
  EXPECT_FALSE(more.completed);
  EXPECT_NEAR(more.v_m_s, 0.7, 1e-9);  // full speed through the seam
  EXPECT_NEAR(more.remaining_m, last_lap.remaining_m + 2 * path.length(), 1e-9);
}

}  // namespace
