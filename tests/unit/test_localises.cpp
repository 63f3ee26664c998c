// LOCALISES (seed 000, Section III-A, eq. 1-8).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <set>

#include "test_support.hpp"
#include "icp_sim_scan.hpp"
#include "icp_test_data.hpp"
#include "tnr/localisation/localises.hpp"

namespace tnr {
namespace {

using namespace tnr::loc;

TEST(Localises, Eq1DisturbancesLieOnTheEllipsoidSurface) {
  const LocalisesConfig cfg;
  const auto d = eq1_disturbances(cfg);
  ASSERT_EQ(d.size(), 25u);
  std::set<std::tuple<long, long, long>> seen;
  int top = 0, bottom = 0;
  for (const auto& e : d) {
    const double s = std::pow(e.dx / cfg.x_m, 2) + std::pow(e.dy / cfg.y_m, 2) + std::pow(e.dtheta / cfg.theta_rad, 2);
    EXPECT_NEAR(s, 1.0, 1e-12);
    seen.insert({std::lround(e.dx * 1e6), std::lround(e.dy * 1e6), std::lround(e.dtheta * 1e6)});
    if (std::abs(e.dtheta - cfg.theta_rad) < 1e-9) ++top;
    if (std::abs(e.dtheta + cfg.theta_rad) < 1e-9) ++bottom;
  }
  EXPECT_EQ(seen.size(), 25u);  // no duplicates (in particular no repeated pole)
  EXPECT_LE(top, 1);
  EXPECT_LE(bottom, 1);
  // Regularly spaced: equal-area bands, so the heading offsets are evenly spread in [-theta, theta].
  double mean = 0;
  for (const auto& e : d) mean += e.dtheta;
  EXPECT_NEAR(mean / 25, 0.0, 1e-12);
  // Nearest-neighbour distances on the unit sphere are all similar (no clumps).
  double dmin = 1e9, dmax = 0;
  for (std::size_t i = 0; i < d.size(); ++i) {
    double best = 1e9;
    const Eigen::Vector3d a(d[i].dx / cfg.x_m, d[i].dy / cfg.y_m, d[i].dtheta / cfg.theta_rad);
    for (std::size_t j = 0; j < d.size(); ++j)
      if (i != j)
        best = std::min(best, (a - Eigen::Vector3d(d[j].dx / cfg.x_m, d[j].dy / cfg.y_m, d[j].dtheta / cfg.theta_rad)).norm());
    dmin = std::min(dmin, best);
    dmax = std::max(dmax, best);
  }
  EXPECT_GT(dmin / dmax, 0.6);
  LocalisesConfig c7 = cfg;
  c7.samples = 7;
  EXPECT_EQ(eq1_disturbances(c7).size(), 7u);
}

TEST(Localises, Eq3CompoundsInOrder) {
  const Eigen::Isometry3d a = Eigen::Translation3d(1, 0, 0) * Eigen::AngleAxisd(std::numbers::pi / 2, Eigen::Vector3d::UnitZ());
  const Eigen::Isometry3d b(Eigen::Translation3d(2, 0, 0));
  const Eigen::Isometry3d steps[] = {a, b};
  const Eigen::Isometry3d T = eq3_compound(steps);
  // b is expressed in a's frame: 2 m along a's x axis, which is the world's y.
  EXPECT_NEAR(T.translation().x(), 1.0, 1e-12);
  EXPECT_NEAR(T.translation().y(), 2.0, 1e-12);
  EXPECT_TRUE(eq3_compound({}).isApprox(Eigen::Isometry3d::Identity()));
}

TEST(Localises, Eq4Eq6Eq7ByHand) {
  const Eigen::Isometry3d T_kl = Eigen::Translation3d(3, 1, 0) * Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ());
  // An ICP answer off by 0.1 rad about z and (0.3, 0.4, 0), applied on the left.
  const Eigen::Isometry3d off = Eigen::Translation3d(0.3, 0.4, 0) * Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitZ());
  const Eigen::Isometry3d M = eq4_error(off * T_kl, T_kl);
  EXPECT_TRUE(M.isApprox(off, 1e-12));
  EXPECT_NEAR(eq6_translation_error(M), 0.5, 1e-12);
  EXPECT_NEAR(eq7_rotation_error(M), 0.1, 1e-9);
  EXPECT_NEAR(eq7_rotation_error(Eigen::Isometry3d::Identity()), 0.0, 1e-12);
  // The disturbed start E_p (+) kT_l.
  const Disturbance d{0.5, -0.2, 0.05};
  const Eigen::Isometry3d E = disturbance_transform(d);
  EXPECT_TRUE(disturbed_start(E, T_kl).isApprox(E * T_kl));
  EXPECT_NEAR(eq6_translation_error(eq4_error(disturbed_start(E, T_kl), T_kl)), std::hypot(0.5, 0.2), 1e-12);
  EXPECT_NEAR(eq7_rotation_error(eq4_error(disturbed_start(E, T_kl), T_kl)), 0.05, 1e-9);
}

TEST(Localises, Eq8IsStrict) {
  const LocalisesConfig c;
  EXPECT_TRUE(eq8_sample_ok(0.19, 0.08, c));
  EXPECT_FALSE(eq8_sample_ok(0.2, 0.0, c));
  EXPECT_FALSE(eq8_sample_ok(0.0, 0.09, c));
}

IcpConfig localiser_icp() {
  IcpConfig c;
  c.max_correspondence_distance_m = 2.0;  // disturbances up to 1.5 m
  return c;
}

// The real pair's reference, built as LOCALISES's z_k.
IcpTarget real_pair_reference(const IcpConfig& icp) {
  IcpTarget z_k(icp);
  EXPECT_EQ(z_k.build(test::real_pair().target, 1), IcpStatus::Ready);
  return z_k;
}

TEST(Localises, RealPairLocalisesDeterministicallyOnAnyThreadCount) {
  const auto& pair = test::real_pair();
  const IcpConfig icp = localiser_icp();
  const IcpTarget z_k = real_pair_reference(icp);
  LocalisesConfig cfg;
  cfg.seed = 5;
  Localises serial(icp, cfg);
  const auto a = serial.run(z_k, pair.source, pair.small_gicp);
  const auto b = serial.run(z_k, pair.source, pair.small_gicp);
  cfg.threads = 2;
  Localises parallel(icp, cfg);
  const auto c = parallel.run(z_k, pair.source, pair.small_gicp);
  EXPECT_TRUE(a.localises) << "max e_t " << a.max_e_t << " max e_r " << a.max_e_r;
  EXPECT_EQ(a.icp_calls, 25);
  ASSERT_EQ(a.samples.size(), 25u);
  for (std::size_t p = 0; p < 25; ++p) {
    EXPECT_EQ(a.samples[p].e_t, b.samples[p].e_t);
    EXPECT_EQ(a.samples[p].e_t, c.samples[p].e_t);
    EXPECT_EQ(a.samples[p].e_r, c.samples[p].e_r);
  }
  EXPECT_EQ(a.localises, c.localises);
  EXPECT_LT(a.max_e_t, 0.1);
}

TEST(Localises, ASampleRepeatWouldRefuseForItsInlierRatioFails) {
  // The real pair localises by eq. (8); a minimum inlier ratio just above its worst sample's
  // fails exactly the samples below it, and one just below changes nothing.
  const auto& pair = test::real_pair();
  const IcpConfig icp = localiser_icp();
  const IcpTarget z_k = real_pair_reference(icp);
  LocalisesConfig cfg;
  const auto seed_only = Localises(icp, cfg).run(z_k, pair.source, pair.small_gicp);
  ASSERT_TRUE(seed_only.localises);
  ASSERT_GT(seed_only.min_inlier_ratio, 0.3);
  ASSERT_LT(seed_only.min_inlier_ratio, 1.0);
  const double worst = seed_only.min_inlier_ratio;
  cfg.min_inlier_ratio = worst - 1e-6;
  EXPECT_TRUE(Localises(icp, cfg).run(z_k, pair.source, pair.small_gicp).localises);
  cfg.min_inlier_ratio = worst + 1e-6;
  const auto strict = Localises(icp, cfg).run(z_k, pair.source, pair.small_gicp);
  EXPECT_FALSE(strict.localises);
  for (std::size_t p = 0; p < strict.samples.size(); ++p) {
    EXPECT_EQ(strict.samples[p].inlier_ratio, seed_only.samples[p].inlier_ratio);  // same ICPs
    EXPECT_EQ(strict.samples[p].ok, seed_only.samples[p].inlier_ratio >= cfg.min_inlier_ratio) << p;
  }
}

TEST(Localises, FailsWhereTheScanIsFarFromTheMap) {
  // z_l taken 12 m down a corridor from z_k: the map barely overlaps, the disturbed runs miss.
  const auto world = sim::World::load(std::string(tnr::test::config_dir()) + "/worlds/hallway.yaml", 1, 1);
  const Eigen::Isometry3d k = test::sensor_pose(world, 5.0, 0.0, 0.0);
  const Eigen::Isometry3d l = test::sensor_pose(world, 17.0, 0.0, 0.0);
  const auto zk = test::voxelised(test::to_feature_cloud(test::cast_hdl32e_scan(world, k, 6.0, 900)), 0.2);
  const auto zl = test::voxelised(test::to_feature_cloud(test::cast_hdl32e_scan(world, l, 6.0, 900, 0.01, 2)), 0.2);
  const IcpConfig icp = localiser_icp();
  IcpTarget z_k(icp);
  ASSERT_NE(z_k.build(zk, 1), IcpStatus::TooFewPoints);
  LocalisesConfig cfg;
  cfg.stop_at_first_failure = true;
  Localises L(icp, cfg);
  const auto r = L.run(z_k, zl, k.inverse() * l);
  EXPECT_FALSE(r.localises);
  EXPECT_LT(r.icp_calls, 25);  // stopped at the first failure
  EXPECT_GE(r.icp_calls, 1);
}

}  // namespace
}  // namespace tnr
