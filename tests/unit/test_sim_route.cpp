// The Husky on a simulated route, closed loop through the real base driver and the firmware
// model: it follows the route (or the offset path), the true pose sits on the terrain, and the
// base log's odometry (the frames as logged, through a fresh driver) follows the ground truth.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "test_support.hpp"
#include "route_sim.hpp"
#include "tnr/drivers/base_driver.hpp"
#include "world.hpp"

using namespace tnr;

namespace {

sim::World load(const char* name, std::uint64_t seed = 3) {
  return sim::World::load(std::filesystem::path(tnr::test::config_dir()) / "worlds" / (std::string(name) + ".yaml"), seed, seed);
}

double cross_track(const sim::World& w, double x, double y) { return sim::cross_track(w.route(), x, y); }

struct Logged {
  fw::can::Frame frame;
  double t;
};

}  // namespace

TEST(RouteSim, TheTeachPassFollowsTheRouteToItsEnd) {
  const sim::World world = load("hallway");
  sim::RouteSimConfig c;
  std::vector<Logged> log;
  const auto r = sim::simulate_route(world, c, drivers::BaseDriverConfig{}, [&](const fw::can::Frame& f, double t) {
    log.push_back({f, t});
  });
  ASSERT_TRUE(r.reached_end);
  EXPECT_NEAR(r.distance_m, r.route_length_m, 0.1 * r.route_length_m);
  double worst = 0;
  for (const auto& s : r.truth) worst = std::max(worst, std::abs(cross_track(world, s.x, s.y)));
  EXPECT_LT(worst, 0.25);
  // Ground truth at 100 Hz, on the record clock, monotonic.
  ASSERT_GT(r.truth.size(), 100u);
  for (std::size_t i = 1; i < r.truth.size(); ++i) ASSERT_NEAR(r.truth[i].t - r.truth[i - 1].t, 0.01, 1e-6);

  // The logged frames, replayed into a fresh driver, give odometry that follows the truth.
  drivers::BaseDriver replay{drivers::BaseDriverConfig{}};
  for (const Logged& l : log) replay.on_frame(l.frame, l.t);
  const auto& a = r.truth.front();
  const auto& b = r.truth.back();
  const double dx = b.x - a.x, dy = b.y - a.y;
  const double fx = std::cos(a.yaw) * dx + std::sin(a.yaw) * dy, fy = -std::sin(a.yaw) * dx + std::cos(a.yaw) * dy;
  EXPECT_NEAR(replay.odometry().pose().x, fx, 0.02 * r.distance_m + 0.05);
  EXPECT_NEAR(replay.odometry().pose().y, fy, 0.02 * r.distance_m + 0.05);
  EXPECT_NEAR(replay.odometry().pose().yaw, std::remainder(b.yaw - a.yaw, 2 * M_PI), 0.05);
}

TEST(RouteSim, ARepeatPassHoldsItsLateralOffset) {
  const sim::World world = load("hallway");
  sim::RouteSimConfig c;
  c.offset_m = 0.5;
  c.speed_noise_sd = 0.02;
  c.heading_noise_sd_rad_s = 0.02;
  const auto r = sim::simulate_route(world, c, drivers::BaseDriverConfig{}, [](const fw::can::Frame&, double) {});
  ASSERT_TRUE(r.reached_end);
  // After the first metres (the robot starts on the offset path), it stays near +0.5 m.
  std::vector<double> ct;
  for (std::size_t i = r.truth.size() / 5; i < r.truth.size() * 4 / 5; ++i)
    ct.push_back(cross_track(world, r.truth[i].x, r.truth[i].y));
  double mean = 0;
  for (double v : ct) mean += v / static_cast<double>(ct.size());
  EXPECT_NEAR(mean, 0.5, 0.1);
}

TEST(RouteSim, ARampedOffsetStartsOnThePathAlongItAndReachesTheOffsetAtTheRampsEnd) {
  const sim::World world = load("hallway");
  sim::RouteSimConfig c;
  c.offset_m = -1.0;
  c.offset_ramp_m = 6.0;
  const auto r = sim::simulate_route(world, c, drivers::BaseDriverConfig{}, [](const fw::can::Frame&, double) {});
  ASSERT_TRUE(r.reached_end);
  const auto& s0 = r.truth.front();
  EXPECT_NEAR(cross_track(world, s0.x, s0.y), 0.0, 0.02);  // on the taught start, not 1 m off it
  // ... and heading along it: a linear ramp started atan(1 / 6) = 9.5 deg off, near the
  // acquisition gate's 10.3 deg (over it for 1 m in 5 m: such a pass never localised).
  const auto& w = world.route();
  const double taught_yaw = std::atan2(w[1].y - w[0].y, w[1].x - w[0].x);
  EXPECT_NEAR(std::remainder(s0.yaw - taught_yaw, 2 * M_PI), 0.0, 3.0 * M_PI / 180);  // 2.3 deg: the start heading looks 0.5 m on
  // Along the route (distance from the start, the hallway runs straight): half-way up the ramp,
  // about half the offset; past it (and the tracker's settling), the offset itself.
  double at_half = 0, after = 0;
  int n_after = 0;
  for (const auto& s : r.truth) {
    const double along = std::hypot(s.x - s0.x, s.y - s0.y);
    if (std::abs(along - 3.0) < 0.05) at_half = cross_track(world, s.x, s.y);
    if (along > 10.0 && along < 18.0) after += cross_track(world, s.x, s.y), ++n_after;
  }
  EXPECT_NEAR(at_half, -0.5, 0.2);
  ASSERT_GT(n_after, 100);
  EXPECT_NEAR(after / n_after, -1.0, 0.05);
}

TEST(RouteSim, SlipMakesOdometryOverestimate) {
  const sim::World world = load("hallway");
  sim::RouteSimConfig c;
  c.seconds = 10;
  c.wheel_slip = 0.1;
  std::vector<Logged> log;
  const auto r = sim::simulate_route(world, c, drivers::BaseDriverConfig{}, [&](const fw::can::Frame& f, double t) {
    log.push_back({f, t});
  });
  drivers::BaseDriver replay{drivers::BaseDriverConfig{}};
  for (const Logged& l : log) replay.on_frame(l.frame, l.t);
  EXPECT_NEAR(replay.odometry().distance_m() * 0.9, r.distance_m, 0.05 * r.distance_m);
}

TEST(RouteSim, TheBaseSitsOnTheTerrain) {
  const sim::World world = load("underpass");
  sim::RouteSimConfig c;
  const auto r = sim::simulate_route(world, c, drivers::BaseDriverConfig{}, [](const fw::can::Frame&, double) {});
  double max_z = 0, min_pitch = 0;
  for (const auto& s : r.truth) {
    EXPECT_NEAR(s.z, world.ground_height(s.x, s.y), 1e-9);
    max_z = std::max(max_z, s.z);
    min_pitch = std::min(min_pitch, s.pitch);
  }
  EXPECT_GT(max_z, 0.5);           // it climbed the ramp
  EXPECT_LT(min_pitch, -0.08);     // nose up on the way (about 8-10 deg)
}
