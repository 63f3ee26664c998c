// OdometryTrack (the fixed ring of odometry poses), deskew_scan and TaughtPath: the small
// pieces teach and repeat stand on, checked against hand-computed answers.
#include <gtest/gtest.h>

#include <cmath>

#include "alloc_counter.hpp"
#include "tnr/firmware_iface/scan.hpp"
#include "tnr/localisation/deskew.hpp"
#include "tnr/localisation/odometry_track.hpp"
#include "tnr/localisation/taught_path.hpp"

namespace {

using tnr::loc::OdometrySample;
using tnr::loc::OdometryTrack;

TEST(OdometryTrack, InterpolatesPositionAndYawTheShortWay) {
  OdometryTrack track(8);
  ASSERT_TRUE(track.push({0.0, 0.0, 0.0, 3.0}));
  ASSERT_TRUE(track.push({1.0, 2.0, -1.0, -3.0}));  // yaw wrapped through +-pi
  const auto s = track.at_time(0.25);
  ASSERT_TRUE(s);
  EXPECT_NEAR(s->x, 0.5, 1e-12);
  EXPECT_NEAR(s->y, -0.25, 1e-12);
  // From 3.0 to -3.0 the short way is +0.283 rad through pi, not -6 rad.
  const double dyaw = std::remainder(-3.0 - 3.0, 2 * M_PI);
  EXPECT_NEAR(s->yaw, 3.0 + 0.25 * dyaw, 1e-12);
  EXPECT_GT(s->yaw, 3.0);
}

TEST(OdometryTrack, RefusesOldStampsAndHoldsEndsWhenExtrapolating) {
  OdometryTrack track(4);
  EXPECT_TRUE(track.push({1.0, 1, 0, 0}));
  EXPECT_FALSE(track.push({1.0, 5, 0, 0}));
  EXPECT_FALSE(track.push({0.5, 5, 0, 0}));
  EXPECT_TRUE(track.push({2.0, 2, 0, 0}));
  bool ex = false;
  EXPECT_NEAR(track.at_time(5.0, &ex)->x, 2.0, 1e-12);
  EXPECT_TRUE(ex);
  EXPECT_NEAR(track.at_time(1.5, &ex)->x, 1.5, 1e-12);
  EXPECT_FALSE(ex);
}

TEST(OdometryTrack, RingKeepsTheNewestSamplesWithoutAllocating) {
  OdometryTrack track(16);
  tnr::test::AllocationCounter counter;
  for (int i = 0; i < 1000; ++i) track.push({i * 0.01, i * 0.01, 0, 0});
  double x = 0;
  for (int i = 0; i < 100; ++i) x += track.at_time(9.9 + i * 1e-3)->x;
  EXPECT_EQ(counter.count(), 0u);
  EXPECT_GT(x, 0);
  EXPECT_EQ(track.size(), 16u);
  EXPECT_NEAR(track.oldest().t, 9.84, 1e-9);
  EXPECT_NEAR(track.latest().t, 9.99, 1e-9);
}

TEST(Deskew, MovesEachPointToTheReferencePose) {
  // The base drives at 1 m/s along x; a scan of 0.1 s sees a wall point 5 m ahead at each
  // instant. Seen from the pose at the scan's end, every point must land at the same place.
  OdometryTrack track(64);
  for (int i = 0; i <= 20; ++i) track.push({i * 0.01, i * 0.01, 0, 0});
  tnr::fw::Scan scan(200);
  for (int i = 0; i <= 100; ++i) {
    const double t = i * 0.001;  // 0 .. 0.1 s
    tnr::fw::ScanPoint p;
    p.time_s = t;
    p.x = static_cast<float>(5.0 - t);  // the wall is at x = 5 in the odometry frame
    p.y = 1.0f;
    p.z = 0.5f;
    ASSERT_TRUE(scan.push(p));
  }
  std::vector<Eigen::Vector3f> out(scan.size());
  const Eigen::Isometry3d base_from_sensor = Eigen::Isometry3d::Identity();
  const auto st = tnr::loc::deskew_scan(scan, track, base_from_sensor, 0.1, out);
  ASSERT_EQ(st.points, scan.size());
  EXPECT_FALSE(st.extrapolated);
  for (std::size_t i = 0; i < st.points; ++i) EXPECT_NEAR(out[i].x(), 4.9f, 2e-3) << i;
  // Without de-skewing the spread would be the whole 10 cm.
  EXPECT_NEAR(scan.x()[0] - scan.x()[scan.size() - 1], 0.1f, 1e-5);
}

TEST(Deskew, DropsInvalidPointsAndCopiesWithoutOdometry) {
  OdometryTrack empty(4);
  tnr::fw::Scan scan(4);
  tnr::fw::ScanPoint p;
  p.x = 1;
  scan.push(p);
  tnr::fw::ScanPoint zero;
  scan.push(zero);
  std::vector<Eigen::Vector3f> out(4);
  const auto st = tnr::loc::deskew_scan(scan, empty, Eigen::Isometry3d::Identity(), 0.0, out);
  EXPECT_TRUE(st.no_odometry);
  EXPECT_EQ(st.points, 1u);
  EXPECT_EQ(st.invalid, 1u);
  EXPECT_FLOAT_EQ(out[0].x(), 1.0f);
}

TEST(TaughtPath, SignedCrossTrackIsPositiveLeftAndAlongTrackIsArcLength) {
  // An L: 10 m east, then 10 m north.
  const tnr::loc::TaughtPath path({{0, 0}, {10, 0}, {10, 10}});
  EXPECT_DOUBLE_EQ(path.length(), 20.0);
  auto c = path.locate({4, 0.5});
  EXPECT_NEAR(c.cross_track, 0.5, 1e-12);  // north of an eastbound leg: left
  EXPECT_NEAR(c.along_track, 4.0, 1e-12);
  c = path.locate({10.7, 6});
  EXPECT_NEAR(c.cross_track, -0.7, 1e-12);  // east of a northbound leg: right
  EXPECT_NEAR(c.along_track, 16.0, 1e-12);
  c = path.locate({-1, -0.2});  // before the start: the first segment's line
  EXPECT_NEAR(c.cross_track, -0.2, 1e-12);
  EXPECT_NEAR(c.along_track, -1.0, 1e-12);
}

TEST(TaughtPath, ARouteBackPastItsStartIsFollowedNotJumpedAcross) {
  // A square loop (10 m a side, anticlockwise) that ends 0.6 m short of its start: near the
  // start, the last leg (x = 0, extended past its end) is nearer than the first.
  const tnr::loc::TaughtPath path({{0, 0}, {10, 0}, {10, 10}, {0, 10}, {0, 0.6}});
  const Eigen::Vector2d start_left(0.3, 0.5);  // 0.5 m left of the first leg, 0.3 m along
  const auto global = path.locate(start_left);
  EXPECT_GT(global.along_track, 39.0);  // what a nearest-segment search says: the route's end
  const auto near = path.locate_near(start_left, 0.0, 10.0);
  EXPECT_NEAR(near.along_track, 0.3, 1e-12);
  EXPECT_NEAR(near.cross_track, 0.5, 1e-12);
  EXPECT_EQ(near.segment, 0u);
  // A robot 0.5 m inside the loop the whole way round: followed from its last along-track, the
  // offset stays 0.5 m left and the along-track only grows, up to the end.
  const std::vector<Eigen::Vector2d> drive = {{0.3, 0.5}, {5, 0.5}, {9.5, 0.5}, {9.5, 5}, {9.5, 9.5},
                                              {5, 9.5}, {0.5, 9.5}, {0.5, 5}, {0.5, 1.2}, {0.5, 0.9}};
  double along = 0;
  for (const auto& p : drive) {
    const auto c = path.locate_near(p, along, 10.0);
    EXPECT_NEAR(c.cross_track, 0.5, 1e-9) << p.transpose();
    EXPECT_GE(c.along_track, along - 1e-9) << p.transpose();
    along = c.along_track;
  }
  EXPECT_GT(along, 38.0);
  // Windows at and beyond the ends still hold a segment.
  EXPECT_EQ(path.locate_near({-5, 0}, -100.0, 1.0).segment, 0u);
  EXPECT_EQ(path.locate_near({0, 0.2}, 1000.0, 1.0).segment, 3u);
}

TEST(TaughtPath, EachNodeMeasuresOnItsOwnStretch) {
  // Two stretches as two nodes saw them, eastbound: node 0's from x = 0 to 4 (its view of node 1
  // at (4, 0)); node 1's from its own pose, 6 cm to the left of that view (the teach chain's
  // drift), on to x = 8. A robot 0.5 m left of the route, just before x = 4 and localised
  // against node 0, is 0.5 m left of node 0's stretch; the whole path as one polyline finds node
  // 1's stretch, or the jump between the two, nearer, and says 0.45 there.
  const std::vector<Eigen::Vector2d> points = {{0, 0}, {2, 0}, {4, 0}, {4, 0.06}, {6, 0.06}, {8, 0.06}};
  const tnr::loc::TaughtPath path(points, {0, 3});
  ASSERT_EQ(path.span_count(), 2u);
  const Eigen::Vector2d before(3.9, 0.5);
  const auto own = path.locate_in_span(before, 3.9, 0);
  EXPECT_NEAR(own.cross_track, 0.5, 1e-9);
  EXPECT_NEAR(own.along_track, 3.9, 1e-9);
  EXPECT_GT(std::abs(path.locate_near(before, 3.9).cross_track - 0.5), 0.03);
  // Just past node 1's pose, still localised against node 0: node 0's view, extended past its end.
  const auto past = path.locate_in_span(Eigen::Vector2d(4.05, 0.5), 4.0, 0);
  EXPECT_NEAR(past.cross_track, 0.5, 1e-9);
  EXPECT_NEAR(past.along_track, 4.05, 1e-9);
  // Localised against node 1: its own stretch.
  const Eigen::Vector2d after(4.1, 0.56);
  EXPECT_NEAR(path.locate_in_span(after, 4.1, 1).cross_track, 0.5, 1e-9);
  // A window that misses the stretch still measures on the stretch.
  EXPECT_NEAR(path.locate_in_span(after, 100.0, 1, 1.0).cross_track, 0.5, 1e-9);
  // The last node's stretch is its own point: it measures on the stretch before it, extended
  // (not on the jump arriving at it: here 1 cm to the right, then 5 mm back).
  std::vector<Eigen::Vector2d> ended = points;
  ended.push_back({7.995, 0.05});
  const tnr::loc::TaughtPath tail(ended, {0, 3, 6});
  EXPECT_NEAR(tail.locate_in_span(Eigen::Vector2d(8.2, 0.56), 8.0, 2).cross_track, 0.5, 1e-9);
  // Spans that are not ascending from 0 inside the points are ignored: one stretch.
  EXPECT_EQ(tnr::loc::TaughtPath(points, {1, 3}).span_count(), 1u);
  EXPECT_EQ(tnr::loc::TaughtPath(points, {0, 9}).span_count(), 1u);
}

}  // namespace
