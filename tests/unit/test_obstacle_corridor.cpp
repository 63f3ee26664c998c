// ObstacleCorridor: which classified points of a scan stop the robot. A box on the path does; the
// same box beside the corridor, a bridge deck overhead (seed 002's gap: passable), ground seen
// in a cell that was once vertical, and traversable ground do not. The corridor follows a bend.
// Heights are measured from the elevation map's local ground: a ramp rising ahead is no
// obstacle, a box standing on it is.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "runtime/obstacle_corridor.hpp"

namespace {

using tnr::mapping::FeatureCloud;
using tnr::mapping::PointClass;
using tnr::runtime::CorridorQuery;
using tnr::runtime::ObstacleCorridor;
using tnr::runtime::SafetyConfig;

// The sensor 0.62 m above the base origin, as on the Husky.
CorridorQuery query_at(double x, double y, double yaw) {
  CorridorQuery q;
  q.base_from_sensor = Eigen::Isometry3d(Eigen::Translation3d(0.05, 0, 0.62));
  Eigen::Isometry3d T_map_base = Eigen::Isometry3d::Identity();
  T_map_base.translate(Eigen::Vector3d(x, y, 0)).rotate(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
  q.T_map_sensor = T_map_base * q.base_from_sensor;
  q.along_m = x;
  return q;
}

// The flat floor round (x, y), as a scan sees it in front of and beside what stands there.
void add_floor(FeatureCloud& c, const CorridorQuery& q, double x, double y) {
  for (double dx = -0.6; dx <= 0.6; dx += 0.1)
    for (double dy = -0.6; dy <= 0.6; dy += 0.1)
      c.push((q.T_map_sensor.inverse() * Eigen::Vector3d(x + dx, y + dy, 0.0)).cast<float>(), PointClass::Traversable);
}

// Points given in the map frame (z above the ground) stored in the sensor frame, with the floor
// round them.
void add_box(FeatureCloud& c, const CorridorQuery& q, double x, double y, double z0, double z1, PointClass cls) {
  add_floor(c, q, x, y);
  for (double dx = -0.3; dx <= 0.3; dx += 0.15)
    for (double dy = -0.3; dy <= 0.3; dy += 0.15)
      for (double z = z0; z <= z1 + 1e-9; z += 0.1)
        c.push((q.T_map_sensor.inverse() * Eigen::Vector3d(x + dx, y + dy, z)).cast<float>(), cls);
}

const tnr::loc::TaughtPath kStraight({{0, 0}, {5, 0}, {10, 0}, {20, 0}});

TEST(ObstacleCorridor, ABoxOnThePathIsAtItsDistanceFromTheFrontBumper) {
  const CorridorQuery q = query_at(2.0, 0.0, 0.0);
  FeatureCloud c(8000);
  add_box(c, q, 4.5, 0.0, 0.0, 1.0, PointClass::Vertical);  // its near face at 4.2 m
  const auto ob = ObstacleCorridor(SafetyConfig{}).ahead(c, q, kStraight);
  EXPECT_GT(ob.points, 0u);
  EXPECT_NEAR(ob.distance_m, 4.2 - 2.0 - 0.5, 1e-3);
  EXPECT_NEAR(ob.nearest_xy.x(), 4.2, 1e-3);
}

TEST(ObstacleCorridor, BesideTheCorridorOverheadOrOnTheGroundIsNoObstacle) {
  const CorridorQuery q = query_at(2.0, 0.0, 0.0);
  FeatureCloud c(16000);
  add_box(c, q, 4.0, 1.2, 0.0, 1.0, PointClass::Vertical);    // beside: 0.9 m to its near side
  add_box(c, q, 4.0, 0.0, 1.5, 1.8, PointClass::Vertical);    // a bridge deck overhead
  add_box(c, q, 4.0, 0.0, 1.0, 1.2, PointClass::Gap);         // its underside: gap
  add_box(c, q, 3.5, 0.0, 0.0, 0.05, PointClass::Vertical);   // ground where a box stood once
  add_box(c, q, 3.0, 0.0, 0.2, 0.6, PointClass::Traversable);  // a slope ahead, passable
  add_box(c, q, 1.0, 0.0, 0.2, 0.6, PointClass::Vertical);    // behind the robot
  add_box(c, q, 9.0, 0.0, 0.2, 0.6, PointClass::Vertical);    // beyond the 4 m horizon
  const auto ob = ObstacleCorridor(SafetyConfig{}).ahead(c, q, kStraight);
  EXPECT_EQ(ob.points, 0u);
  EXPECT_TRUE(std::isinf(ob.distance_m));
}

TEST(ObstacleCorridor, FewerPointsThanTheMinimumAreRangeNoise) {
  const CorridorQuery q = query_at(0.0, 0.0, 0.0);
  FeatureCloud c(400);
  add_floor(c, q, 2.0, 0.0);
  const int n = SafetyConfig{}.obstacle_min_points;
  for (int i = 0; i + 1 < n; ++i)
    c.push((q.T_map_sensor.inverse() * Eigen::Vector3d(2.0 + 0.01 * i, 0.0, 0.4)).cast<float>(), PointClass::Vertical);
  EXPECT_TRUE(std::isinf(ObstacleCorridor(SafetyConfig{}).ahead(c, q, kStraight).distance_m));
  c.push((q.T_map_sensor.inverse() * Eigen::Vector3d(2.2, 0.0, 0.4)).cast<float>(), PointClass::Vertical);
  EXPECT_NEAR(ObstacleCorridor(SafetyConfig{}).ahead(c, q, kStraight).distance_m, 1.5, 1e-6);
}

TEST(ObstacleCorridor, AJumpBetweenTwoStretchesDoesNotPullAPointBesideTheRouteIntoTheCorridor) {
  // A pruned map's route: two stretches meeting with a 6 mm jump sideways (the chain's drift);
  // the jump's end is the nearest route point for what lies left of it and a little before it.
  const tnr::loc::TaughtPath path({{0, 0}, {1.0, 0}, {2.0, 0}, {2.0014, 0.006}, {3.0, 0.006}, {6.0, 0.006}}, {0, 3});
  const CorridorQuery q = query_at(0.5, 0.0, 0.0);
  FeatureCloud c(8000);
  add_box(c, q, 1.85, 1.3, 0.2, 0.8, PointClass::Vertical);  // a door frame 1.3 m to the left
  EXPECT_EQ(ObstacleCorridor(SafetyConfig{}).ahead(c, q, path).points, 0u);
}

TEST(ObstacleCorridor, WithNoReturnUnderItADeckAheadIsMeasuredFromTheSteepestGround) {
  // A deck 1.5-1.8 m up, 2 m ahead, nothing seen under it: its ground is at most 15 deg of
  // slope above the robot's plane (0.52 m), so it stands 1 m above that, over the robot.
  const CorridorQuery q = query_at(0.0, 0.0, 0.0);
  FeatureCloud c(4000);
  for (double dy = -0.3; dy <= 0.3; dy += 0.1)
    for (double z = 1.5; z <= 1.8; z += 0.1)
      c.push((q.T_map_sensor.inverse() * Eigen::Vector3d(2.0, dy, z)).cast<float>(), PointClass::Vertical);
  EXPECT_EQ(ObstacleCorridor(SafetyConfig{}).ahead(c, q, kStraight).points, 0u);
  // The same at 0.5-0.8 m: under the robot's height above that ground-at-most: an obstacle.
  FeatureCloud low(4000);
  for (double dy = -0.3; dy <= 0.3; dy += 0.1)
    for (double z = 0.9; z <= 1.2; z += 0.1)
      low.push((q.T_map_sensor.inverse() * Eigen::Vector3d(2.0, dy, z)).cast<float>(), PointClass::Vertical);
  EXPECT_GT(ObstacleCorridor(SafetyConfig{}).ahead(low, q, kStraight).points, 0u);
}

TEST(ObstacleCorridor, AnEdgeCountsAsAVerticalDoes) {
  const CorridorQuery q = query_at(0.0, 0.0, 0.0);
  FeatureCloud c(4000);
  add_box(c, q, 2.0, 0.0, 0.2, 0.3, PointClass::Edge);  // a kerb-like step
  EXPECT_GT(ObstacleCorridor(SafetyConfig{}).ahead(c, q, kStraight).points, 0u);
}

TEST(ObstacleCorridor, TheCorridorFollowsTheBendAndTheOffset) {
  // A left bend of radius 3 m from (5, 0); the robot at (4, 0) facing +x.
  std::vector<Eigen::Vector2d> bend;
  for (double s = 0; s < 5.0; s += 0.2) bend.emplace_back(s, 0);
  for (double a = 0; a < M_PI / 2; a += 0.05) bend.emplace_back(5 + 3 * std::sin(a), 3 - 3 * std::cos(a));
  const tnr::loc::TaughtPath path(bend);
  CorridorQuery q = query_at(4.0, 0.0, 0.0);
  const Eigen::Vector2d on_bend(5 + 3 * std::sin(0.6), 3 - 3 * std::cos(0.6));  // 1.8 m along the bend
  const Eigen::Vector2d straight_ahead(8.0, 0.0);  // ahead on a straight corridor, 1.2 m outside the bend
  FeatureCloud c(8000);
  add_box(c, q, straight_ahead.x(), straight_ahead.y(), 0.2, 0.6, PointClass::Vertical);
  EXPECT_EQ(ObstacleCorridor(SafetyConfig{}).ahead(c, q, path).points, 0u);  // off the bend: outside the corridor
  add_box(c, q, on_bend.x(), on_bend.y(), 0.2, 0.6, PointClass::Vertical);
  const auto ob = ObstacleCorridor(SafetyConfig{}).ahead(c, q, path);
  EXPECT_GT(ob.points, 0u);
  EXPECT_NEAR(ob.distance_m, 1.0 + 1.8 - 0.5 - 0.3, 0.15);
  // Driving 0.8 m to the left of the path, the box on the path (0.3 m half-size) lies outside
  // the corridor's 0.34 m half-width.
  q.offset_m = 0.8;
  EXPECT_EQ(ObstacleCorridor(SafetyConfig{}).ahead(c, q, path).points, 0u);
}

// A ramp rising at 10 degrees from x = 3 m: the underpass's crease, where the ramp's surface
// stands over 0.15 m above the plane of a robot still on the flat 1 m on.
double ramp_z(double x) { return x < 3.0 ? 0.0 : (x - 3.0) * std::tan(10.0 * M_PI / 180.0); }

TEST(ObstacleCorridor, ARampRisingAheadIsGroundAndABoxStandingOnItIsAnObstacle) {
  const CorridorQuery q = query_at(1.0, 0.0, 0.0);
  // The scan: the flat, then the ramp, its surface 1-3 m up the slope labelled edge as the
  // crease's cells were.
  FeatureCloud c(20000);
  for (double x = 1.6; x <= 7.0; x += 0.05)
    for (double y = -0.5; y <= 0.5; y += 0.05) {
      const bool up_the_ramp = x >= 4.0 && x <= 6.0;
      c.push((q.T_map_sensor.inverse() * Eigen::Vector3d(x, y, ramp_z(x))).cast<float>(),
             up_the_ramp ? PointClass::Edge : PointClass::Traversable);
    }
  // Above the robot's own plane it would be a wall across the path; above its ground, nothing.
  EXPECT_EQ(ObstacleCorridor(SafetyConfig{}).ahead(c, q, kStraight).points, 0u);
  // A box 0.6 m tall standing on the ramp at 4.5 m.
  for (double dy = -0.3; dy <= 0.3; dy += 0.05)
    for (double z = 0.0; z <= 0.6; z += 0.05)
      c.push((q.T_map_sensor.inverse() * Eigen::Vector3d(4.5, dy, ramp_z(4.5) + z)).cast<float>(), PointClass::Vertical);
  const auto ob = ObstacleCorridor(SafetyConfig{}).ahead(c, q, kStraight);
  EXPECT_GT(ob.points, 0u);
  EXPECT_NEAR(ob.distance_m, 4.5 - 1.0 - 0.5, 1e-3);
}

}  // namespace
