// tnr icp: the real pair through the CLI, --json fields, --init, bad input.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "../unit/icp_test_data.hpp"
#include "test_support.hpp"

namespace tnr {
namespace {

std::string pair_args() {
  return "icp --target " + test::data_path("koide3-fast_gicp/251370668.pcd").string() + " --source " +
         test::data_path("koide3-fast_gicp/251371071.pcd").string();
}

Eigen::Isometry3d json_T(const nlohmann::json& j) {
  Eigen::Matrix4d T;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) T(r, c) = j.at("T").at(r).at(c).get<double>();
  return Eigen::Isometry3d(T);
}

TEST(IcpCli, JsonFromIdentity) {
  const auto r = test::run_tnr(pair_args() + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  for (const char* k : {"T", "converged", "iterations", "time_ms", "status", "inlier_ratio", "residual",
                        "eigenvalues", "degeneracy", "covariance", "correspondences"})
    EXPECT_TRUE(j.contains(k)) << k;
  EXPECT_TRUE(j["converged"].get<bool>());
  EXPECT_EQ(j["status"], "converged");
  EXPECT_GT(j["iterations"].get<int>(), 0);
  EXPECT_GT(j["time_ms"].get<double>(), 0.0);
  const auto T = json_T(j);
  const auto& p = test::real_pair();
  EXPECT_LT(test::translation_error(T, p.small_gicp), 0.05);
  EXPECT_LT(test::translation_error(T, p.relative), 0.05);
}

TEST(IcpCli, TextOutputAndInitFile) {
  test::TempDir dir;
  // Start 0.4 m off the reference.
  test::write_text(dir / "init.txt", "1 0 0 0.9\n0 1 0 0.5\n0 0 1 0\n0 0 0 1\n");
  const auto r = test::run_tnr(pair_args() + " --init " + (dir / "init.txt").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::istringstream in(r.out);
  Eigen::Matrix4d T;
  for (int i = 0; i < 16; ++i) in >> T(i / 4, i % 4);
  EXPECT_LT(test::translation_error(Eigen::Isometry3d(T), test::real_pair().small_gicp), 0.05);
  const auto x = test::run_tnr(pair_args() + " --init-xyzrpy 0.3,0.3,0,0,0,0.05 --json");
  ASSERT_EQ(x.exit_code, 0) << x.err;
  EXPECT_LT(test::translation_error(json_T(nlohmann::json::parse(x.out)), test::real_pair().small_gicp), 0.05);
}

TEST(IcpCli, BadInputIsExit2) {
  test::TempDir dir;
  EXPECT_EQ(test::run_tnr("icp --target /nonexistent.pcd --source /nonexistent2.pcd").exit_code, 2);
  test::write_text(dir / "bad.txt", "1 2 3\n");
  EXPECT_EQ(test::run_tnr(pair_args() + " --init " + (dir / "bad.txt").string()).exit_code, 2);
  EXPECT_EQ(test::run_tnr(pair_args() + " --init-xyzrpy 1,2,3").exit_code, 2);
  test::write_text(dir / "icp.yaml", "registration:\n  metric: plane_to_banana\n");
  const auto r = test::run_tnr(pair_args() + " --config " + (dir / "icp.yaml").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("registration.metric"), std::string::npos) << r.err;
  test::write_text(dir / "typo.yaml", "rejection:\n  trim_ration: 0.9\n");
  EXPECT_EQ(test::run_tnr(pair_args() + " --config " + (dir / "typo.yaml").string()).exit_code, 2);
  EXPECT_EQ(test::run_tnr("icp --source x.pcd").exit_code, 2);  // --target missing
}

TEST(IcpCli, ShippedConfigLoadsAndSeed000PresetWorks) {
  test::TempDir dir;
  test::write_text(dir / "icp.yaml", "preset: seed000\n");
  const auto r = test::run_tnr(pair_args() + " --json --config " + (dir / "icp.yaml").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["preset"], "seed000");
  EXPECT_LT(test::translation_error(json_T(j), test::real_pair().small_gicp), 0.05);
}

}  // namespace
}  // namespace tnr
