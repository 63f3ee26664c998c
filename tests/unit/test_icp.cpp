// The ICP (issue 6): the real HDL-32E pair against both published references, both metrics,
// class-aware matching (seed 002 eq. 4), degeneracy in a simulated corridor, statuses, fixed memory.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "test_support.hpp"
#include "alloc_counter.hpp"
#include "icp_sim_scan.hpp"
#include "icp_test_data.hpp"
#include "tnr/localisation/icp.hpp"

namespace tnr {
namespace {

using loc::Icp;
using loc::IcpConfig;
using loc::IcpStatus;
using loc::IcpTarget;
using mapping::FeatureCloud;
using mapping::PointClass;
using test::real_pair;
using test::rotation_error;
using test::translation_error;

constexpr double kDeg = std::numbers::pi / 180.0;

Eigen::Isometry3d xyz_yaw(double x, double y, double z, double yaw) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(x, y, z);
  return T;
}

// Within 5 cm / 1 deg of each reference (they differ from each other by 1.9 cm / 0.23 deg).
void expect_near_references(const Eigen::Isometry3d& T, const char* what) {
  const auto& p = real_pair();
  EXPECT_LT(translation_error(T, p.relative), 0.05) << what;
  EXPECT_LT(translation_error(T, p.small_gicp), 0.05) << what;
  EXPECT_LT(rotation_error(T, p.relative), 1.0 * kDeg) << what;
  EXPECT_LT(rotation_error(T, p.small_gicp), 1.0 * kDeg) << what;
}

loc::IcpResult register_real(const IcpConfig& c, const Eigen::Isometry3d& init) {
  IcpTarget target(c);
  EXPECT_EQ(target.build(real_pair().target, 1), IcpStatus::Ready);
  Icp icp(c);
  return icp.align(target, real_pair().source, init, 1);
}

TEST(Icp, ReferencesAgreeAsDocumented) {
  const auto& p = real_pair();
  EXPECT_GT(p.target.size(), 3000u);
  EXPECT_GT(p.source.size(), 3000u);
  EXPECT_NEAR(translation_error(p.relative, p.small_gicp), 0.019, 0.002);
  EXPECT_NEAR(rotation_error(p.relative, p.small_gicp), 0.23 * kDeg, 0.02 * kDeg);
}

TEST(Icp, RealPairPointToPlaneFromIdentity) {
  IcpConfig c;
  const auto r = register_real(c, Eigen::Isometry3d::Identity());
  EXPECT_EQ(r.status, IcpStatus::Converged);
  EXPECT_TRUE(r.converged());
  EXPECT_GT(r.inlier_ratio, 0.8);
  EXPECT_GT(r.correspondences, 3000u);
  EXPECT_GT(r.degeneracy, 1e-4);
  EXPECT_TRUE(r.covariance.allFinite());
  EXPECT_GT(r.covariance(0, 0), 0.0);
  expect_near_references(r.T_target_source, "point-to-plane from identity");
}

TEST(Icp, RealPairPointToPointFromIdentity) {
  IcpConfig c;
  c.metric = loc::ErrorMetric::PointToPoint;
  c.max_iterations = 60;
  const auto r = register_real(c, Eigen::Isometry3d::Identity());
  EXPECT_EQ(r.status, IcpStatus::Converged);
  expect_near_references(r.T_target_source, "point-to-point from identity");
}

TEST(Icp, RealPairFromPerturbedStarts) {
  IcpConfig c;
  IcpTarget target(c);
  ASSERT_EQ(target.build(real_pair().target, 1), IcpStatus::Ready);
  Icp icp(c);
  const auto& ref = real_pair().small_gicp;
  const Eigen::Isometry3d starts[] = {xyz_yaw(0.5, 0, 0, 0), xyz_yaw(-0.4, 0.4, 0.1, 3 * kDeg),
                                      xyz_yaw(0, -0.5, 0, -5 * kDeg), xyz_yaw(0.3, 0.3, -0.1, 5 * kDeg)};
  for (const auto& d : starts) {
    const auto r = icp.align(target, real_pair().source, d * ref, 7);
    EXPECT_TRUE(r.converged()) << loc::to_string(r.status);
    expect_near_references(r.T_target_source, "perturbed start");
  }
}

TEST(Icp, Seed000PresetOnRealPair) {
  const IcpConfig c = loc::seed000_preset();
  EXPECT_DOUBLE_EQ(c.reading_fraction, 0.15);
  EXPECT_DOUBLE_EQ(c.reference_fraction, 0.25);
  EXPECT_DOUBLE_EQ(c.trim_ratio, 0.90);
  EXPECT_DOUBLE_EQ(c.max_normal_angle_rad, 0.79);
  EXPECT_EQ(c.max_iterations, 40);
  EXPECT_EQ(c.metric, loc::ErrorMetric::PointToPlane);
  const auto r = register_real(c, Eigen::Isometry3d::Identity());
  EXPECT_TRUE(r.status == IcpStatus::Converged || r.status == IcpStatus::MaxIterations) << loc::to_string(r.status);
  EXPECT_LT(r.inlier_ratio, 0.91);  // trimmed to 90 % (and the normal filter)
  expect_near_references(r.T_target_source, "seed000 preset");
}

TEST(Icp, MahalanobisAndKernelsStillRegister) {
  for (auto k : {loc::RobustKernel::Huber, loc::RobustKernel::Cauchy, loc::RobustKernel::Tukey}) {
    IcpConfig c;
    c.mahalanobis = true;
    c.kernel = k;
    c.kernel_scale_m = 0.3;
    const auto r = register_real(c, Eigen::Isometry3d::Identity());
    EXPECT_TRUE(r.converged()) << loc::to_string(k);
    expect_near_references(r.T_target_source, "mahalanobis + kernel");
  }
}

TEST(Icp, SameSeedSameResult) {
  IcpConfig c = loc::seed000_preset();
  IcpTarget target(c);
  ASSERT_EQ(target.build(real_pair().target, 3), IcpStatus::Ready);
  Icp a(c), b(c);
  const auto ra = a.align(target, real_pair().source, Eigen::Isometry3d::Identity(), 11);
  const auto rb = b.align(target, real_pair().source, Eigen::Isometry3d::Identity(), 11);
  EXPECT_EQ(ra.T_target_source.matrix(), rb.T_target_source.matrix());
  EXPECT_EQ(ra.iterations, rb.iterations);
}

// An Icp keeps the pairs it found on a target (the nearest target point to a position and the
// gap to the second) for its next call on the same build of that target; LOCALISES's P runs
// gain from it. Those are facts about the target alone, so no answer may depend on them: a
// warm Icp must give, bit for bit, what a fresh one gives, whatever it aligned before (other
// starts, other seeds and sub-samples, another target built into the same object).
TEST(Icp, WhatItLearntOfATargetNeverChangesAnAnswer) {
  const auto& p = real_pair();
  for (const IcpConfig& c : {IcpConfig{}, loc::seed000_preset()}) {
    IcpTarget target(c);
    ASSERT_EQ(target.build(p.target, 1), IcpStatus::Ready);
    Icp warm(c);
    warm.prepare_source(p.source);
    const Eigen::Isometry3d starts[] = {xyz_yaw(1.2, -0.5, 0, 0.15) * p.small_gicp, Eigen::Isometry3d::Identity(),
                                        xyz_yaw(-0.8, 0.6, 0, -0.1) * p.small_gicp};
    std::uint64_t seed = 5;
    Eigen::Isometry3d last_result = Eigen::Isometry3d::Identity();
    for (const auto& init : starts) {
      Icp fresh(c);
      const auto rf = fresh.align(target, p.source, init, seed);
      const auto rw = warm.align(target, p.source, init, seed);
      EXPECT_TRUE(rf.T_target_source.matrix() == rw.T_target_source.matrix()) << c.reading_fraction;
      EXPECT_EQ(rf.iterations, rw.iterations);
      EXPECT_EQ(rf.correspondences, rw.correspondences);
      last_result = rw.T_target_source;
      ++seed;  // the preset sub-samples: another sample of the same reading
    }
    // The same object rebuilt on the target's points in reverse order: the same surfaces, but
    // index j now names another point. The warm Icp starts where its last call ended, so its
    // first queries sit on the remembered ones; only forgetting what it learnt of the first
    // build keeps it from pairing with whatever point now has a remembered index.
    FeatureCloud reversed(p.target.size());
    for (std::size_t k = p.target.size(); k-- > 0;)
      reversed.push(p.target.points()[k], p.target.classes()[k], p.target.variances()[k]);
    ASSERT_EQ(target.build(reversed, 1), IcpStatus::Ready);
    const Eigen::Isometry3d& where_it_ended = last_result;
    Icp fresh(c);
    const auto rf = fresh.align(target, p.source, where_it_ended, seed - 1);  // the last call's sample
    const auto rw = warm.align(target, p.source, where_it_ended, seed - 1);
    EXPECT_TRUE(rf.T_target_source.matrix() == rw.T_target_source.matrix());
    EXPECT_EQ(rf.iterations, rw.iterations);
  }
}

// A bumpy surface z = base + 0.1 sin(x) cos(y) on a grid.
void bumpy(FeatureCloud& c, double base, PointClass cls, const Eigen::Isometry3d& T = Eigen::Isometry3d::Identity()) {
  for (double x = -4; x <= 4; x += 0.2)
    for (double y = -4; y <= 4; y += 0.2)
      c.push((T * Eigen::Vector3d(x, y, base + 0.15 * std::sin(1.3 * x) * std::cos(1.1 * y))).cast<float>(), cls);
}

TEST(Icp, ClassAwareMatchesOnlyWithinAClass) {
  // Target: the same bumpy sheet twice, 0.3 m apart, the lower traversable, the upper a gap.
  // Source: only the upper sheet (gap), seen 0.25 m lower: it lies 5 cm above the *traversable*
  // sheet. Unclassified ICP pairs it with the wrong sheet; class-aware only with the gap sheet.
  FeatureCloud target(4000), source(2000);
  bumpy(target, 0.0, PointClass::Traversable);
  bumpy(target, 0.3, PointClass::Gap);
  bumpy(source, 0.05, PointClass::Gap);
  const Eigen::Isometry3d truth = xyz_yaw(0, 0, 0.25, 0);
  for (bool aware : {false, true}) {
    IcpConfig c;
    c.class_aware = aware;
    c.max_correspondence_distance_m = 0.5;
    IcpTarget t(c);
    ASSERT_EQ(t.build(target, 1), IcpStatus::Ready);
    Icp icp(c);
    const auto r = icp.align(t, source, Eigen::Isometry3d::Identity(), 1);
    const double err = translation_error(r.T_target_source, truth);
    if (aware) {
      EXPECT_TRUE(r.converged());
      EXPECT_LT(err, 0.01);
    } else {
      EXPECT_GT(err, 0.2);  // went to the wrong sheet
    }
  }
  // Source points of a class the target lacks find no partner at all.
  FeatureCloud edges(2000);
  bumpy(edges, 0.05, PointClass::Edge);
  IcpConfig c;
  c.class_aware = true;
  IcpTarget t(c);
  ASSERT_EQ(t.build(target, 1), IcpStatus::Ready);
  Icp icp(c);
  const auto r = icp.align(t, edges, Eigen::Isometry3d::Identity(), 1);
  EXPECT_EQ(r.status, IcpStatus::TooFewCorrespondences);
  EXPECT_EQ(r.correspondences, 0u);
  // The pairs one source's points found lie in their classes' target buckets; another source
  // whose point i has another class must not inherit point i's pair (a warm Icp answers as a
  // fresh one does). The second source starts exactly where the first ended, so every one of
  // its queries sits on a remembered one: only the bucket check keeps it off the gap sheet.
  FeatureCloud gap(2000), traversable(2000);
  bumpy(gap, 0.05, PointClass::Gap);
  bumpy(traversable, 0.05, PointClass::Traversable);
  Icp warm(c), fresh(c);
  const auto rg = warm.align(t, gap, Eigen::Isometry3d::Identity(), 1);
  ASSERT_TRUE(rg.converged());
  const auto rw = warm.align(t, traversable, rg.T_target_source, 1);
  const auto rf = fresh.align(t, traversable, rg.T_target_source, 1);
  EXPECT_TRUE(rw.T_target_source.matrix() == rf.T_target_source.matrix());
  EXPECT_LT(translation_error(rw.T_target_source, xyz_yaw(0, 0, -0.05, 0)), 0.01);  // onto the traversable sheet
}

FeatureCloud sim_cloud(const sim::World& world, const Eigen::Isometry3d& pose, double crop_m, std::uint64_t seed) {
  const auto pts = test::cast_hdl32e_scan(world, pose, crop_m, 900, 0.01, seed);
  return test::voxelised(test::to_feature_cloud(pts), 0.2);
}

TEST(Icp, CorridorDegeneracyIsVisibleAlongItsAxis) {
  const auto world = sim::World::load(std::string(tnr::test::config_dir()) + "/worlds/hallway.yaml", 1, 1);
  const Eigen::Isometry3d a = test::sensor_pose(world, 10.0, 0.0, 0.0);
  const Eigen::Isometry3d b = test::sensor_pose(world, 10.3, 0.05, 0.02);
  const FeatureCloud target = sim_cloud(world, a, 8.0, 1), source = sim_cloud(world, b, 8.0, 2);
  IcpConfig c;
  IcpTarget t(c);
  ASSERT_NE(t.build(target, 1), IcpStatus::TooFewPoints);
  Icp icp(c);
  const auto r = icp.align(t, source, a.inverse() * b, 1);
  // The eigenvector of the smallest eigenvalue points along the corridor (x).
  const Eigen::Matrix<double, 6, 1> v = r.eigenvectors.col(0);
  EXPECT_GT(std::abs(v(0)), 0.9) << v.transpose();
  // Its covariance: far more uncertain along the corridor than across it.
  const double hall_ratio = r.covariance(0, 0) / r.covariance(1, 1);
  EXPECT_GT(hall_ratio, 5.0);
  // A cluttered forest is far better conditioned.
  const auto forest = sim::World::load(std::string(tnr::test::config_dir()) + "/worlds/forest.yaml", 1, 1);
  const Eigen::Isometry3d fa = test::sensor_pose(forest, 10.0, 0.0, 0.0);
  const Eigen::Isometry3d fb = test::sensor_pose(forest, 10.3, 0.05, 0.02);
  IcpTarget ft(c);
  ASSERT_NE(ft.build(sim_cloud(forest, fa, 8.0, 1), 1), IcpStatus::TooFewPoints);
  const auto rf = icp.align(ft, sim_cloud(forest, fb, 8.0, 2), fa.inverse() * fb, 1);
  const double forest_ratio = rf.covariance(0, 0) / rf.covariance(1, 1);
  EXPECT_GT(hall_ratio, 3 * forest_ratio) << hall_ratio << " vs " << forest_ratio;
  RecordProperty("hallway_cov_xx_over_yy", std::to_string(hall_ratio));
  RecordProperty("forest_cov_xx_over_yy", std::to_string(forest_ratio));
}

// Problem of the ring pattern: a spinning lidar draws the same rings on floor and walls from any
// pose, so normals that tilt about the rings (kNN over one ring) and raw points that move with
// the sensor pull a registration towards "no motion". Two HDL-32E scans 0.24 m apart along the
// hallway (scan 103 vs 100 of a 0.8 m/s drive) must register within 5 mm of the truth, with the
// shipped settings (config/icp.yaml: 0.25 m voxel grid) and with each metric that uses normals.
TEST(Icp, HallwayRingPatternDoesNotPullTowardsNoMotion) {
  const auto world = sim::World::load(std::string(tnr::test::config_dir()) + "/worlds/hallway.yaml", 1, 1);
  const Eigen::Isometry3d a = test::sensor_pose(world, 8.0, 0.0, 0.0);
  const Eigen::Isometry3d b = test::sensor_pose(world, 8.24, 0.0, 0.0);
  const auto cloud = [&](const Eigen::Isometry3d& pose, std::uint64_t seed) {
    return test::voxelised(test::to_feature_cloud(test::cast_hdl32e_scan(world, pose, 60.0, 1800, 0.01, seed)), 0.25);
  };
  const FeatureCloud target = cloud(a, 1), source = cloud(b, 2);
  const Eigen::Isometry3d truth = a.inverse() * b;
  struct Variant {
    const char* name;
    loc::ErrorMetric metric;
    loc::NormalMethod normals;
    double radius, limit_m;
  };
  // GICP as shipped (kNN covariances, both clouds), GICP on radius neighbourhoods, and
  // point-to-plane on checked radius normals (weaker: ~1 cm; the old kNN point-to-plane was
  // 1.8 cm short of the truth on the same pair from the simulated pcap).
  const Variant variants[] = {{"gicp_knn", loc::ErrorMetric::Gicp, loc::NormalMethod::Knn, 1.0, 0.005},
                              {"gicp_radius", loc::ErrorMetric::Gicp, loc::NormalMethod::Radius, 1.0, 0.005},
                              {"point_to_plane_radius", loc::ErrorMetric::PointToPlane, loc::NormalMethod::Radius, 0.75, 0.012}};
  for (const auto& v : variants) {
    const auto metric = v.metric;
    IcpConfig c;
    c.metric = metric;
    c.normal_method = v.normals;
    c.normal_radius_m = v.radius;
    IcpTarget t(c);
    ASSERT_EQ(t.build(target, 1), IcpStatus::Ready);
    Icp icp(c);
    const auto r = icp.align(t, source, Eigen::Isometry3d::Identity(), 1);
    EXPECT_TRUE(r.converged()) << loc::to_string(metric) << " " << loc::to_string(r.status);
    const double err = translation_error(r.T_target_source, truth);
    EXPECT_LT(err, v.limit_m) << v.name << ": " << r.T_target_source.translation().transpose() << " vs "
                              << truth.translation().transpose();
    RecordProperty(std::string("hallway_err_mm_") + v.name, std::to_string(err * 1e3));
  }
}

TEST(Icp, RealPairGicpMatchesBothReferences) {
  IcpConfig c;
  c.metric = loc::ErrorMetric::Gicp;
  c.normal_method = loc::NormalMethod::Knn;  // as shipped (config/icp.yaml)
  const auto r = register_real(c, Eigen::Isometry3d::Identity());
  EXPECT_EQ(r.status, IcpStatus::Converged);
  EXPECT_TRUE(r.covariance.allFinite());
  // At 0.25 m small_gicp's own GICP lands 0.7 cm / 0.33 deg from its reference (issue 6); this
  // one 0.95 cm / 0.09 deg, and 2.9 cm / 0.24 deg from relative.txt (1.94 cm / 0.23 deg from
  // small_gicp's T: no variant tried lands within that spread of both; see docs/icp.md).
  const auto& p = real_pair();
  EXPECT_LT(translation_error(r.T_target_source, p.relative), 0.032);
  EXPECT_LT(translation_error(r.T_target_source, p.small_gicp), 0.012);
  EXPECT_LT(rotation_error(r.T_target_source, p.relative), 0.3 * kDeg);
  EXPECT_LT(rotation_error(r.T_target_source, p.small_gicp), 0.2 * kDeg);
  RecordProperty("gicp_vs_small_gicp_cm", std::to_string(100 * translation_error(r.T_target_source, p.small_gicp)));
  RecordProperty("gicp_vs_relative_cm", std::to_string(100 * translation_error(r.T_target_source, p.relative)));
  // A prepared source gives exactly the same answer.
  IcpTarget t(c);
  ASSERT_EQ(t.build(p.target, 1), IcpStatus::Ready);
  Icp icp(c);
  const auto plain = icp.align(t, p.source, Eigen::Isometry3d::Identity(), 1);
  icp.prepare_source(p.source);
  const auto reused = icp.align(t, p.source, Eigen::Isometry3d::Identity(), 1);
  icp.release_source();
  EXPECT_TRUE(plain.T_target_source.isApprox(reused.T_target_source, 1e-9));
}

// small_gicp's reference T is what its GICP gives at a 0.1 m voxel grid: this GICP on the same
// input reproduces it to a millimetre, which pins the metric (plane-regularised covariances of
// the 10 nearest, Segal's weighting, the left-perturbation Gauss-Newton) to small_gicp's.
TEST(Icp, RealPairGicpAtTenCentimetresReproducesSmallGicp) {
  const auto t = tools::read_cloud(test::data_path("koide3-fast_gicp/251370668.pcd").string());
  const auto s = tools::read_cloud(test::data_path("koide3-fast_gicp/251371071.pcd").string());
  const FeatureCloud target = test::voxelised(test::to_feature_cloud(t.points), 0.1);
  const FeatureCloud source = test::voxelised(test::to_feature_cloud(s.points), 0.1);
  IcpConfig c;
  c.metric = loc::ErrorMetric::Gicp;
  c.normal_method = loc::NormalMethod::Knn;
  IcpTarget tgt(c);
  ASSERT_EQ(tgt.build(target, 1), IcpStatus::Ready);
  Icp icp(c);
  const auto r = icp.align(tgt, source, Eigen::Isometry3d::Identity(), 1);
  ASSERT_EQ(r.status, IcpStatus::Converged);
  const auto& p = real_pair();
  EXPECT_LT(translation_error(r.T_target_source, p.small_gicp), 0.003);
  EXPECT_LT(rotation_error(r.T_target_source, p.small_gicp), 0.02 * kDeg);
  // ... and so sits 1.9-2.0 cm from relative.txt, the references' own spread.
  EXPECT_LT(translation_error(r.T_target_source, p.relative), 0.022);
  RecordProperty("gicp_0.1_vs_small_gicp_mm", std::to_string(1000 * translation_error(r.T_target_source, p.small_gicp)));
}

TEST(Icp, StatusesForEmptyAndTooFew) {
  IcpConfig c;
  FeatureCloud empty(10), few(10);
  for (int i = 0; i < 5; ++i) few.push(Eigen::Vector3f(static_cast<float>(i), 0, 0), PointClass::Unknown);
  IcpTarget t(c);
  EXPECT_EQ(t.build(empty, 1), IcpStatus::TooFewPoints);
  EXPECT_FALSE(t.ready());
  Icp icp(c);
  EXPECT_EQ(icp.align(t, real_pair().source, Eigen::Isometry3d::Identity(), 1).status, IcpStatus::TooFewPoints);
  EXPECT_EQ(t.build(few, 1), IcpStatus::TooFewPoints);
  ASSERT_EQ(t.build(real_pair().target, 1), IcpStatus::Ready);
  EXPECT_EQ(icp.align(t, empty, Eigen::Isometry3d::Identity(), 1).status, IcpStatus::TooFewPoints);
  EXPECT_EQ(icp.align(t, few, Eigen::Isometry3d::Identity(), 1).status, IcpStatus::TooFewPoints);
  // Far away: nothing within the correspondence distance.
  const auto far = xyz_yaw(500, 0, 0, 0);
  EXPECT_EQ(icp.align(t, real_pair().source, far, 1).status, IcpStatus::TooFewCorrespondences);
  EXPECT_EQ(loc::to_string(IcpStatus::Converged), "converged");
  EXPECT_EQ(loc::to_string(IcpStatus::TooFewCorrespondences), "too_few_correspondences");
}

TEST(Icp, AlignNeverAllocates) {
  for (int variant = 0; variant < 6; ++variant) {
    IcpConfig c = variant == 3 ? loc::seed000_preset() : IcpConfig{};
    if (variant == 4) c.metric = loc::ErrorMetric::Gicp;
    if (variant == 5) c.metric = loc::ErrorMetric::Gicp, c.class_aware = true, c.normal_method = loc::NormalMethod::Knn;
    if (variant == 1) c.metric = loc::ErrorMetric::PointToPoint, c.mahalanobis = true;
    if (variant == 2) c.class_aware = true, c.trim_ratio = 0.8, c.kernel = loc::RobustKernel::Huber;
    c.max_source_points = 20000;
    IcpTarget t(c);
    ASSERT_EQ(t.build(real_pair().target, 1), IcpStatus::Ready);
    Icp icp(c);
    icp.align(t, real_pair().source, Eigen::Isometry3d::Identity(), 1);  // warm
    test::AllocationCounter counter;
    const auto r = icp.align(t, real_pair().source, xyz_yaw(0.2, 0, 0, 0.01), 2);
    EXPECT_EQ(counter.count(), 0u) << "variant " << variant;
    EXPECT_GT(r.iterations, 0);
  }
}

}  // namespace
}  // namespace tnr
