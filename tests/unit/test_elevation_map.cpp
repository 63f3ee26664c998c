// The extended elevation map (seed 002, Section 3 and the classes of Section 4) on scenes with
// known answers, the moving grid, the Kalman update, the fixed-memory contract.
#include <gtest/gtest.h>

#include <array>
#include <cmath>

#include "alloc_counter.hpp"
#include "elevation_scenes.hpp"
#include "test_support.hpp"
#include "tnr/mapping/elevation_map.hpp"
#include "tnr/mapping/kalman_height.hpp"

namespace {

using tnr::mapping::CellView;
using tnr::mapping::ElevationMap;
using tnr::mapping::ElevationMapConfig;
using tnr::mapping::FeatureCloud;
using tnr::mapping::PointClass;
using tnr::test::Scene;
using tnr::test::sensor_at;

ElevationMapConfig small_config(double size = 20.0) {
  ElevationMapConfig c;
  c.size_m = size;
  return c;
}

// Inserts the scene seen from `T`, classifies; returns the map.
ElevationMap map_of(const Scene& s, const Eigen::Isometry3d& T, ElevationMapConfig c = small_config()) {
  ElevationMap m(c);
  const auto pts = s.in_sensor_frame(T);
  m.insert(pts, T);
  m.classify();
  return m;
}

PointClass class_at(const ElevationMap& m, double x, double y) {
  const auto v = m.cell_at({x, y});
  return v ? v->cls : PointClass::Unknown;
}

// Share of the observed cells in [x0,x1]x[y0,y1] that have class `c`.
double share(const ElevationMap& m, double x0, double x1, double y0, double y1, PointClass c) {
  std::size_t all = 0, hit = 0;
  m.for_each_observed([&](const CellView& v) {
    if (v.centre.x() < x0 || v.centre.x() > x1 || v.centre.y() < y0 || v.centre.y() > y1) return;
    ++all;
    if (v.cls == c) ++hit;
  });
  return all ? static_cast<double>(hit) / static_cast<double>(all) : 0.0;
}

TEST(KalmanHeight, IsTheProductOfTwoGaussians) {
  // Closed form: N(m1, v1) * N(m2, v2) ~ N((m1 v2 + m2 v1) / (v1 + v2), v1 v2 / (v1 + v2)).
  const auto e = tnr::mapping::kalman_height_update({1.0, 0.04}, 2.0, 0.01);
  EXPECT_NEAR(e.mean, (1.0 * 0.01 + 2.0 * 0.04) / 0.05, 1e-12);
  EXPECT_NEAR(e.variance, 0.04 * 0.01 / 0.05, 1e-12);
  // Precision adds up: 1/v = 1/v1 + 1/v2.
  EXPECT_NEAR(1.0 / e.variance, 1.0 / 0.04 + 1.0 / 0.01, 1e-9);
  // The more certain measurement pulls harder.
  EXPECT_GT(e.mean, 1.5);
}

TEST(KalmanHeight, NEqualMeasurementsGiveSigmaSquaredOverN) {
  tnr::mapping::HeightEstimate e{0.3, 0.02};
  for (int k = 2; k <= 50; ++k) {
    e = tnr::mapping::kalman_height_update(e, 0.3, 0.02);
    EXPECT_NEAR(e.variance, 0.02 / k, 1e-12) << k;
    EXPECT_NEAR(e.mean, 0.3, 1e-12);
  }
}

TEST(ElevationMap, CellVarianceFollowsTheRangeLinearSensorModel) {
  ElevationMapConfig c = small_config();
  ElevationMap m(c);
  // 10 returns of the same spot 5 m away: variance (base + per_m * 5) / 10.
  std::vector<Eigen::Vector3f> pts(10, Eigen::Vector3f(3.0f, 4.0f, 0.0f));
  m.insert(pts, Eigen::Isometry3d::Identity());
  const auto v = m.cell_at({3.0, 4.0});
  ASSERT_TRUE(v);
  const double r = c.variance_base_m2 + c.variance_per_m_m2 * 5.0;
  EXPECT_NEAR(v->variance, r / 10.0, 1e-7);
  EXPECT_EQ(v->count, 10u);
  // The same at 12 m is less certain.
  ElevationMap far(c);
  std::vector<Eigen::Vector3f> p12(10, Eigen::Vector3f(0.0f, 0.0f, -12.0f));
  const auto T = sensor_at(-5.0, -5.0, 12.0);
  far.insert(p12, T);
  const auto w = far.cell_at({-5.0, -5.0});
  ASSERT_TRUE(w);
  EXPECT_NEAR(w->variance, (c.variance_base_m2 + c.variance_per_m_m2 * 12.0) / 10.0, 1e-7);
  EXPECT_GT(w->variance, v->variance);
}

TEST(ElevationMap, FlatGroundIsTraversable) {
  Scene s;
  s.patch(-6, 6, -6, 6, 0.0);
  const auto m = map_of(s, sensor_at(0, 0, 0.9));
  EXPECT_GT(share(m, -5.5, 5.5, -5.5, 5.5, PointClass::Traversable), 0.97);
  const auto v = m.cell_at({2.0, 1.0});
  ASSERT_TRUE(v);
  EXPECT_NEAR(v->height, 0.0, 0.01);
  EXPECT_NEAR(v->lowest, 0.0, 0.05);
  EXPECT_EQ(v->intervals, 1);
}

TEST(ElevationMap, AWallIsVertical) {
  Scene s;
  s.patch(-2, 8, -3, 3, 0.0);
  s.wall_x(5.02, -2, 2, 0.0, 2.0);
  const auto m = map_of(s, sensor_at(0, 0, 0.9));
  for (double y = -1.5; y <= 1.5; y += 0.5) EXPECT_EQ(class_at(m, 5.02, y), PointClass::Vertical) << y;
  EXPECT_EQ(class_at(m, 3.0, 0.0), PointClass::Traversable);
  const auto v = m.cell_at({5.02, 0.0});
  ASSERT_TRUE(v);
  EXPECT_GT(v->height_spread, m.config().vertical_variance_m2);
  EXPECT_NEAR(v->min_z, 0.0, 0.05);
  EXPECT_NEAR(v->max_z, 2.0, 0.05);
}

TEST(ElevationMap, BridgeDeckOverGroundIsAPassableGap) {
  // A deck 4.5 m up (0.7 m thick), x in [4, 8], over flat ground; the sensor sees ground and
  // the deck's underside.
  Scene s;
  s.patch(-2, 10, -3, 3, 0.0);
  s.patch(4, 8, -3, 3, 4.5);
  s.patch(4, 8, -3, 3, 5.2, 0.05);
  const auto m = map_of(s, sensor_at(0, 0, 0.9));
  for (double x = 4.5; x <= 7.5; x += 0.5) {
    const auto v = m.cell_at({x, 0.5});
    ASSERT_TRUE(v) << x;
    EXPECT_EQ(v->cls, PointClass::Gap) << x;
    EXPECT_NEAR(v->lowest, 0.0, 0.05) << x;  // the ground under the bridge
    EXPECT_GE(v->intervals, 2) << x;
    // A plain mean-height map would put this cell metres up: a wall across the path.
    EXPECT_GT(v->mean, m.config().robot_height_m) << x;
    EXPECT_GT(v->feature.z(), 4.4f);  // the gap's feature: the deck's underside
  }
  EXPECT_GT(share(m, 4.3, 7.7, -2.5, 2.5, PointClass::Gap), 0.95);
}

TEST(ElevationMap, GapBecomesVerticalWhenTheGapFillsIn) {
  // Seed 002: a gap cell turns vertical when later data (an occluded part) closes the gap.
  Scene s;
  s.patch(3, 4, -0.5, 0.5, 0.0);
  s.patch(3, 4, -0.5, 0.5, 2.0);
  ElevationMap m(small_config());
  const auto T = sensor_at(0, 0, 0.9);
  m.insert(s.in_sensor_frame(T), T);
  m.classify();
  EXPECT_EQ(class_at(m, 3.5, 0.0), PointClass::Gap);
  Scene fill;
  fill.wall_y(0.02, 3.0, 4.0, 0.0, 2.0);  // a wall under the overhang, seen later
  m.insert(fill.in_sensor_frame(T), T);
  m.classify();
  EXPECT_EQ(class_at(m, 3.5, 0.02), PointClass::Vertical);
  EXPECT_EQ(class_at(m, 3.5, 0.3), PointClass::Gap);  // untouched cells keep their class
}

TEST(ElevationMap, VerticalBecomesAGapWhenTheGroundUnderAnOverhangIsSeen) {
  // Seed 002, Sec. 3: a cell may change "from the label 'vertical cell' ... to the label 'gap
  // cell'". Seen from afar, a bridge's front face (x = 4, z 2.8 to 3.5) fills its cells with
  // one tall interval: vertical. Once the ground under it is seen, the cell holds the ground and
  // the deck with 2.8 m between them: a gap, passable at the ground.
  Scene face;
  face.wall_x(4.02, -0.5, 0.5, 2.8, 3.5);
  ElevationMap m(small_config());
  const auto T = sensor_at(0, 0, 0.9);
  m.insert(face.in_sensor_frame(T), T);
  m.classify();
  EXPECT_EQ(class_at(m, 4.05, 0.0), PointClass::Vertical);
  Scene ground;
  ground.patch(3.0, 5.0, -0.5, 0.5, 0.0);
  m.insert(ground.in_sensor_frame(T), T);
  m.classify();
  const auto v = m.cell_at({4.05, 0.0});
  ASSERT_TRUE(v);
  EXPECT_EQ(v->cls, PointClass::Gap);
  EXPECT_NEAR(v->lowest, 0.0, 0.05);
  EXPECT_GE(v->intervals, 2);
}

TEST(ElevationMap, ACurbTopIsAnEdge) {
  // Street at 0, a 25 cm curb at y = 2 (face included), pavement beyond.
  Scene s;
  s.noise = 0.005f;
  s.patch(-1, 6, -2, 1.99, 0.0);
  s.wall_y(2.0, -1, 6, 0.0, 0.25);
  s.patch(-1, 6, 2.01, 4, 0.25);
  const auto m = map_of(s, sensor_at(0, 0, 0.9));
  std::size_t edges = 0, n = 0;
  for (double x = 0.05; x < 5.0; x += 0.1) {
    ++n;
    // The first pavement cells above the face.
    if (class_at(m, x, 2.05) == PointClass::Edge || class_at(m, x, 2.15) == PointClass::Edge) ++edges;
  }
  EXPECT_GT(static_cast<double>(edges) / static_cast<double>(n), 0.9);
  EXPECT_EQ(class_at(m, 2.0, 0.0), PointClass::Traversable);  // the street
  EXPECT_EQ(class_at(m, 2.0, 3.2), PointClass::Traversable);  // the pavement, away from the curb
  // A 10 cm step is not an edge.
  Scene low;
  low.noise = 0.005f;
  low.patch(-1, 6, -2, 1.99, 0.0);
  low.patch(-1, 6, 2.0, 4, 0.10);
  const auto m2 = map_of(low, sensor_at(0, 0, 0.9));
  EXPECT_LT(share(m2, 0, 5, 1.8, 2.3, PointClass::Edge), 0.05);
}

TEST(ElevationMap, TreeTrunkUnderACanopy) {
  // Trunk r = 0.15 m at (5, 0) up to the canopy, canopy underside 3 m up over a 2 m radius.
  Scene s;
  s.patch(0, 9, -4, 4, 0.0);
  s.cylinder(5, 0, 0.15, 0.0, 3.0);
  for (double x = 3; x <= 7; x += 0.04)
    for (double y = -2; y <= 2; y += 0.04)
      if ((x - 5) * (x - 5) + y * y <= 4.0) s.add(x, y, 3.0 + 0.3 * std::sin(3 * x) * std::cos(2 * y));
  const auto m = map_of(s, sensor_at(0, 0, 0.9));
  // The trunk: one interval from the ground to the canopy, a tall spread.
  EXPECT_EQ(class_at(m, 5.15, 0.0), PointClass::Vertical);
  EXPECT_EQ(class_at(m, 4.85, 0.0), PointClass::Vertical);
  // Under the canopy, away from the trunk: passable, the lowest elevation is the ground.
  EXPECT_GT(share(m, 3.5, 6.5, 0.6, 1.3, PointClass::Gap), 0.9);
  const auto v = m.cell_at({4.0, 1.0});
  ASSERT_TRUE(v);
  EXPECT_NEAR(v->lowest, 0.0, 0.05);
  // Beyond the canopy: ground.
  EXPECT_EQ(class_at(m, 8.0, 0.0), PointClass::Traversable);
}

TEST(ElevationMap, LowBranchUnderCanopyBlocks) {
  // Ground, a branch 0.5 m up, a canopy 3.5 m up: only the first gap counts, and it is lower
  // than the robot: not passable.
  Scene s;
  s.patch(3, 4, -0.5, 0.5, 0.0);
  s.patch(3, 4, -0.5, 0.5, 0.5);
  s.patch(3, 4, -0.5, 0.5, 3.5);
  const auto m = map_of(s, sensor_at(0, 0, 0.9));
  EXPECT_EQ(class_at(m, 3.5, 0.0), PointClass::Vertical);
}

TEST(ElevationMap, SlopeWithinSevenDegreesIsTraversableSteeperIsAbove) {
  for (const double deg : {0.0, 3.0, 5.0, 6.0}) {
    Scene s;
    s.patch(1, 6, -3, 3, 0.0, 0.025, std::tan(deg * M_PI / 180.0), 0.0);
    const auto m = map_of(s, sensor_at(0, 0, 0.9));
    // 6 deg is 1 deg from the threshold: with 1 cm noise on 10 cm cells some cells cross it.
    EXPECT_GT(share(m, 1.5, 5.5, -2.5, 2.5, PointClass::Traversable), deg < 6 ? 0.95 : 0.8) << deg;
  }
  for (const double deg : {8.5, 10.0, 20.0}) {
    Scene s;
    s.patch(1, 6, -3, 3, 0.0, 0.025, 0.0, std::tan(deg * M_PI / 180.0));
    const auto m = map_of(s, sensor_at(0, 0, 0.9));
    EXPECT_GT(share(m, 1.5, 5.5, -2.5, 2.5, PointClass::Above), 0.9) << deg;
  }
}

TEST(ElevationMap, RollAndPitchOfThePoseAreApplied) {
  // The robot on a slope: the sensor pitched 9 deg and rolled 4 deg over level ground. With
  // its 6-DoF pose the ground comes out level; ignoring roll/pitch it would look like a slope.
  Scene s;
  s.patch(-5, 5, -5, 5, 0.0);
  const auto T = sensor_at(0.5, -0.3, 0.9, 4 * M_PI / 180, 9 * M_PI / 180, 0.7);
  const auto pts = s.in_sensor_frame(T);
  ElevationMap m(small_config());
  m.insert(pts, T);
  m.classify();
  EXPECT_GT(share(m, -4.5, 4.5, -4.5, 4.5, PointClass::Traversable), 0.97);
  const auto v = m.cell_at({3.0, 2.0});
  ASSERT_TRUE(v);
  EXPECT_NEAR(v->height, 0.0, 0.01);

  Eigen::Isometry3d level = T;
  level.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  ElevationMap wrong(small_config());
  wrong.insert(pts, level);
  wrong.classify();
  EXPECT_LT(share(wrong, -4.5, 4.5, -4.5, 4.5, PointClass::Traversable), 0.2);
}

TEST(ElevationMap, MovingTheGridKeepsCellsInPlaceAndClearsWhatLeft) {
  ElevationMapConfig c = small_config(4.0);  // 40 x 40 cells, window [-2, 2)
  ElevationMap m(c);
  ASSERT_EQ(m.cells_per_side(), 40);
  Scene s;
  s.noise = 0;
  for (double x = -1.95; x < 2.0; x += 0.1)
    for (double y = -1.95; y < 2.0; y += 0.1) {
      s.add(x, y, 0.01 * x + 0.02 * y);
      s.add(x + 0.02, y + 0.02, 0.01 * x + 0.02 * y);
    }
  const auto T = sensor_at(0, 0, 0.0);
  // Points nearer than min_range are dropped; keep them all for this bookkeeping test.
  ElevationMapConfig c0 = c;
  c0.min_range_m = 0.0;
  ElevationMap g(c0);
  g.insert(s.in_sensor_frame(T), T);
  g.classify();
  EXPECT_EQ(g.observed_cells(), 1600u);
  const auto kept_before = g.cell_at({0.55, 0.55});
  ASSERT_TRUE(kept_before);

  g.move_to({1.0, 0.0});  // window x in [-1, 3)
  EXPECT_NEAR(g.centre().x(), 1.05, 1e-9);
  EXPECT_EQ(g.observed_cells(), 1200u);  // 10 columns left
  const auto kept = g.cell_at({0.55, 0.55});
  ASSERT_TRUE(kept);
  EXPECT_EQ(kept->height, kept_before->height);
  EXPECT_EQ(kept->variance, kept_before->variance);
  EXPECT_EQ(kept->count, kept_before->count);
  EXPECT_EQ(kept->cls, kept_before->cls);
  EXPECT_FALSE(g.cell_at({-1.5, 0.0}));  // left the grid
  EXPECT_FALSE(g.cell_at({2.5, 0.0}));   // entered: empty (its storage held x = -1.5 before)
  // New data in the entered part lands there.
  std::vector<Eigen::Vector3f> p(3, Eigen::Vector3f(2.55f, 0.05f, 0.3f));
  g.insert(p, T);
  ASSERT_TRUE(g.cell_at({2.55, 0.05}));
  EXPECT_NEAR(g.cell_at({2.55, 0.05})->height, 0.3, 1e-6);

  g.move_to({0.0, 0.0});  // back: the area that re-enters was cleared, not resurrected
  EXPECT_FALSE(g.cell_at({-1.5, 0.0}));
  EXPECT_FALSE(g.cell_at({2.55, 0.05}));
  ASSERT_TRUE(g.cell_at({0.55, 0.55}));
  EXPECT_EQ(g.cell_at({0.55, 0.55})->height, kept_before->height);

  g.move_to({0.3, -0.7});  // both axes at once
  EXPECT_FALSE(g.cell_at({-1.9, 0.0}));
  EXPECT_FALSE(g.cell_at({0.0, 1.5}));
  EXPECT_TRUE(g.cell_at({0.0, -0.5}));
  std::size_t visited = 0;
  g.for_each_observed([&](const CellView&) { ++visited; });
  EXPECT_EQ(visited, g.observed_cells());

  g.move_to({100.0, 100.0});  // a jump larger than the grid: everything leaves
  EXPECT_EQ(g.observed_cells(), 0u);
}

TEST(ElevationMap, ForEachObservedIsRowMajorInMapCoordinates) {
  ElevationMap m(small_config(4.0));
  m.move_to({-0.73, 0.42});
  std::vector<Eigen::Vector3f> p;
  for (double y : {-1.0, 0.5, 1.5})
    for (double x : {1.0, -1.5, 0.25}) p.emplace_back(static_cast<float>(x), static_cast<float>(y), -1.5f);
  m.insert(p, sensor_at(-0.73, 0.42, 1.5));
  std::vector<Eigen::Vector2d> seen;
  m.for_each_observed([&](const CellView& v) { seen.push_back(v.centre); });
  ASSERT_EQ(seen.size(), 9u);
  for (std::size_t k = 1; k < seen.size(); ++k) {
    const bool ordered = seen[k].y() > seen[k - 1].y() || (seen[k].y() == seen[k - 1].y() && seen[k].x() > seen[k - 1].x());
    EXPECT_TRUE(ordered) << k;
  }
}

TEST(ElevationMap, CountsWhereThePointsWent) {
  ElevationMap m(small_config(10.0));
  std::vector<Eigen::Vector3f> p = {{0, 0, 0},          {0.2f, 0.1f, 0},   {3, 0, -1},
                                    {200, 0, 0},        {30, 0, -1},       {std::nanf(""), 0, 0},
                                    {3, 0.01f, -1}};
  const auto st = m.insert(p, Eigen::Isometry3d::Identity());
  EXPECT_EQ(st.invalid, 2u);
  EXPECT_EQ(st.out_of_range, 2u);  // 0.22 m (the robot itself) and 200 m
  EXPECT_EQ(st.outside_grid, 1u);  // 30 m: beyond the 10 m grid
  EXPECT_EQ(st.inserted, 2u);
  EXPECT_EQ(st.touched_cells, 1u);
}

TEST(ElevationMap, FeaturesPerClassAreBoundedRandomAndDeterministic) {
  Scene s;
  s.patch(-6, 9, -6, 6, 0.0);
  s.wall_x(6.0, -5, 5, 0, 2);
  s.patch(2, 4, -5, 5, 4.5);
  ElevationMapConfig c = small_config();
  c.features_per_class = 200;
  const auto m = map_of(s, sensor_at(0, 0, 0.9), c);
  const auto counts = m.class_counts();
  ASSERT_GT(counts[index_of(PointClass::Traversable)], 1000u);
  ASSERT_GT(counts[index_of(PointClass::Gap)], 200u);
  ASSERT_GT(counts[index_of(PointClass::Vertical)], 50u);
  FeatureCloud a(2000), b(2000), d(2000);
  const std::size_t na = m.extract_features(a, 42);
  EXPECT_EQ(na, a.size());
  m.extract_features(b, 42);
  m.extract_features(d, 43);
  std::array<std::size_t, tnr::mapping::kPointClassCount> per{};
  for (auto cls : a.classes()) ++per[index_of(cls)];
  EXPECT_EQ(per[index_of(PointClass::Unknown)], 0u);
  EXPECT_EQ(per[index_of(PointClass::Traversable)], 200u);
  EXPECT_EQ(per[index_of(PointClass::Gap)], 200u);
  EXPECT_EQ(per[index_of(PointClass::Vertical)], std::min<std::size_t>(200, counts[index_of(PointClass::Vertical)]));
  ASSERT_EQ(a.size(), b.size());
  bool same = true, differs = false;
  for (std::size_t k = 0; k < a.size(); ++k) same = same && a.points()[k] == b.points()[k];
  for (std::size_t k = 0; k < std::min(a.size(), d.size()); ++k) differs = differs || a.points()[k] != d.points()[k];
  EXPECT_TRUE(same);
  EXPECT_TRUE(differs);
  // Each feature is its cell's point: vertical ones at the wall's foot, gap ones under the deck.
  for (std::size_t k = 0; k < a.size(); ++k) {
    const auto v = m.cell_at(a.points()[k].head<2>().cast<double>());
    ASSERT_TRUE(v);
    EXPECT_EQ(v->cls, a.classes()[k]);
    EXPECT_EQ(v->feature, a.points()[k]);
    if (a.classes()[k] == PointClass::Vertical) {
      EXPECT_LT(a.points()[k].z(), 0.1f);
    }
    if (a.classes()[k] == PointClass::Gap) {
      EXPECT_NEAR(a.points()[k].z(), 4.5f, 0.06f);
    }
    EXPECT_GT(a.variances()[k], 0.0f);
  }
  // Sampled at random, not the first cells in row order: traversable features cover the map.
  float ymin = 1e9f, ymax = -1e9f;
  for (std::size_t k = 0; k < a.size(); ++k)
    if (a.classes()[k] == PointClass::Traversable) ymin = std::min(ymin, a.points()[k].y()), ymax = std::max(ymax, a.points()[k].y());
  EXPECT_GT(ymax - ymin, 8.0f);
}

TEST(ElevationMap, LabelPointsTagsEachPointWithItsCellsClass) {
  Scene s;
  s.patch(-2, 8, -3, 3, 0.0);
  s.wall_x(5.02, -2, 2, 0.0, 2.0);
  const auto T = sensor_at(0, 0, 0.9, 0.02, -0.03, 0.4);
  const auto m = map_of(s, T);
  const std::vector<Eigen::Vector3f> probe = s.in_sensor_frame(T);
  FeatureCloud out(probe.size() + 10);
  const std::vector<Eigen::Vector3f> extra = {T.inverse().cast<float>() * Eigen::Vector3f(5.02f, 0.0f, 1.0f),
                                              T.inverse().cast<float>() * Eigen::Vector3f(3.0f, 0.5f, 0.0f),
                                              T.inverse().cast<float>() * Eigen::Vector3f(50.0f, 0.0f, 0.0f)};
  EXPECT_EQ(m.label_points(extra, T, out), 3u);
  EXPECT_EQ(out.classes()[0], PointClass::Vertical);
  EXPECT_EQ(out.classes()[1], PointClass::Traversable);
  EXPECT_EQ(out.classes()[2], PointClass::Unknown);  // outside the grid
  EXPECT_EQ(out.points()[0], extra[0]);              // written unchanged, sensor frame
  EXPECT_GT(out.variances()[1], 0.0f);
  FeatureCloud tiny(2);
  EXPECT_EQ(m.label_points(extra, T, tiny), 2u);  // full: stops
}

TEST(ElevationMap, InsertClassifyAndExtractAllocateNothing) {
  Scene s;
  s.patch(-8, 8, -8, 8, 0.0, 0.05);
  s.wall_x(6.0, -5, 5, 0, 2);
  s.patch(2, 4, -5, 5, 4.5, 0.05);
  ElevationMapConfig c = small_config();
  ElevationMap m(c);
  const auto T1 = sensor_at(0, 0, 0.9), T2 = sensor_at(0.3, 0.1, 0.9, 0.01, 0.02, 0.1);
  const auto p1 = s.in_sensor_frame(T1), p2 = s.in_sensor_frame(T2);
  FeatureCloud features(6000), labels(p1.size());
  tnr::fw::Scan scan(p1.size());
  for (const auto& p : p1) scan.push({p.x(), p.y(), p.z(), p.norm(), 0, 0, 0, 0, 0, tnr::fw::ReturnKind::Strongest});
  m.insert(p1, T1);  // warm
  m.classify();

  tnr::test::AllocationCounter allocations;
  for (int k = 0; k < 3; ++k) {
    m.move_to({0.1 * k, 0.0});
    m.insert(p2, T2);
    m.insert(scan, T1);
    m.classify();
    features.clear();
    m.extract_features(features, static_cast<std::uint64_t>(k));
    labels.clear();
    m.label_points(p2, T2, labels);
    (void)m.class_counts();
  }
  EXPECT_EQ(allocations.count(), 0u);
  EXPECT_GT(features.size(), 1000u);
  std::printf("footprint %.1f MiB for %d x %d cells\n", static_cast<double>(m.footprint_bytes()) / 1048576.0,
              m.cells_per_side(), m.cells_per_side());
  EXPECT_GT(m.footprint_bytes(), 200u * 200u * 40u);
}

TEST(ElevationMap, ScanOverloadMatchesPointOverload) {
  Scene s;
  s.patch(-5, 5, -5, 5, 0.0, 0.05);
  s.wall_x(3.0, -2, 2, 0, 2);
  const auto T = sensor_at(0.2, 0.1, 0.9, 0.0, 0.05, 0.0);
  const auto p = s.in_sensor_frame(T);
  tnr::fw::Scan scan(p.size());
  for (const auto& q : p) scan.push({q.x(), q.y(), q.z(), q.norm(), 0, 0, 0, 0, 0, tnr::fw::ReturnKind::Strongest});
  ElevationMap a(small_config()), b(small_config());
  const auto sa = a.insert(p, T);
  const auto sb = b.insert(scan, T);
  a.classify();
  b.classify();
  EXPECT_EQ(sa.inserted, sb.inserted);
  EXPECT_EQ(a.class_counts(), b.class_counts());
}

// Up to 4 intervals live in the cell's cache line; a config asking for more keeps them in a side
// array. Both keep the same set, and the lowest/highest return are the set's hull.
TEST(ElevationMap, IntervalsBeyondTheInlineFourKeepEveryLevel) {
  std::vector<Eigen::Vector3f> pts;
  for (int level = 5; level >= 0; --level) pts.emplace_back(3.0f, 4.0f, 0.5f * static_cast<float>(level) - 1.0f);
  for (int cap : {4, 8}) {
    ElevationMapConfig c = small_config();
    c.max_intervals = cap;
    ElevationMap m(c);
    m.insert(pts, Eigen::Isometry3d::Identity());
    m.classify();
    const auto v = m.cell_at({3.0, 4.0});
    ASSERT_TRUE(v);
    EXPECT_EQ(v->intervals, cap == 4 ? 4 : 6) << cap;
    EXPECT_FLOAT_EQ(v->min_z, -1.0f) << cap;
    EXPECT_FLOAT_EQ(v->max_z, 1.5f) << cap;
    // With 8 every level is its own interval: the lowest traversable elevation is the bottom one.
    if (cap == 8) {
      EXPECT_FLOAT_EQ(v->lowest, -1.0f);
    }
  }
}

TEST(ElevationMap, TouchedOverflowStillClassifiesEverything) {
  Scene s;
  s.patch(-5, 5, -5, 5, 0.0);
  ElevationMapConfig c = small_config();
  c.max_touched_cells = 100;
  const auto m = map_of(s, sensor_at(0, 0, 0.9), c);
  EXPECT_GT(share(m, -4.5, 4.5, -4.5, 4.5, PointClass::Traversable), 0.97);
}

// A simulated HDL-32E driving towards and under the bridge of the underpass world (seed 002's
// Figs 1-2). Its top beam is +10.7 deg, so the deck is seen from afar while approaching; the
// grid moves with the robot and keeps what it saw.
TEST(ElevationMap, SimulatedUnderpassKeepsThePathUnderTheBridgePassable) {
  const auto world = tnr::sim::World::load("underpass", 1, 1);
  // Where the deck is over the path: cast straight up from the ground.
  double deck_from = 1e9, deck_to = -1e9;
  for (double x = -10; x < 50; x += 0.1) {
    tnr::sim::Hit hit;
    const tnr::sim::Ray up{{x, 0.0, world.ground_height(x, 0.0) + 0.2}, {0, 0, 1}};
    if (world.cast(up, 0.0, 0.0, 10.0, hit) && hit.range > 2.0) deck_from = std::min(deck_from, x), deck_to = std::max(deck_to, x);
  }
  ASSERT_LT(deck_from, deck_to);
  ElevationMapConfig c = small_config(40.0);
  ElevationMap m(c);
  for (double x = deck_from - 16; x <= deck_from + 1; x += 1.0) {
    const auto T = sensor_at(x, 0.0, world.ground_height(x, 0.0) + 0.9);
    m.move_to({x, 0.0});
    m.insert(tnr::test::hdl32e_scan(world, T), T);
    m.classify();
  }
  // Under the deck, cells where only the ground was seen are traversable ground; cells where
  // ground and deck were both seen are gaps whose lowest elevation is the ground. Either way
  // the passage stays passable, where a mean-height map puts some of them metres up.
  std::size_t seen = 0, passable = 0, both = 0, gaps = 0, blocking_mean = 0;
  m.for_each_observed([&](const CellView& v) {
    if (v.centre.x() < deck_from + 0.5 || v.centre.x() > deck_to - 0.5 || std::abs(v.centre.y()) > 1.5) return;
    if (v.cls == PointClass::Unknown) return;
    ++seen;
    const double g = world.ground_height(v.centre.x(), v.centre.y());
    const bool at_ground = std::abs(v.lowest - g) < 0.1;
    if (at_ground && (v.cls == PointClass::Gap || v.cls == PointClass::Traversable)) ++passable;
    if (v.max_z - g < 2.0) return;  // the deck not seen from this cell
    ++both;
    if (v.cls == PointClass::Gap && at_ground) ++gaps;
    if (v.mean - g > c.robot_height_m) ++blocking_mean;
  });
  std::printf("underpass: deck over x in [%.1f, %.1f]; under it %zu of %zu cells passable; %zu cells saw ground and "
              "deck: %zu gaps at ground level, %zu would block in a mean-height map\n",
              deck_from, deck_to, passable, seen, both, gaps, blocking_mean);
  ASSERT_GT(seen, 100u);
  ASSERT_GT(both, 50u);
  EXPECT_GT(static_cast<double>(passable) / static_cast<double>(seen), 0.9);
  EXPECT_GT(static_cast<double>(gaps) / static_cast<double>(both), 0.9);
  // The HDL-32E sees much more ground than deck there, so a plain mean blocks only some of
  // them (the analytic bridge above shows the full effect); any one of them is a wall across a
  // path that is in fact free.
  EXPECT_GT(static_cast<double>(blocking_mean) / static_cast<double>(both), 0.05);
}

}  // namespace
