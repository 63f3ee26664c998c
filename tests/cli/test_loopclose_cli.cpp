// `tnr loopclose` (seed 002, Section 5) on a real simulated teach pass round the `loop` world
// (85 m back to its start): loops found and verified, the start-end gap closed, the map written
// with the optimised poses, which the simulator's truth judges through `tnr inspect --nodes`.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "test_support.hpp"

namespace {

using tnr::test::q;
using tnr::test::run_tnr;

// The last node's planar error against the truth, relative to the first node (m).
double end_error_m(const std::filesystem::path& nodes_csv, const std::filesystem::path& truth_csv, const std::vector<double>& ext) {
  const auto nodes = tnr::test::read_numeric_csv(nodes_csv), truth = tnr::test::read_numeric_csv(truth_csv);
  const auto sensor_at = [&](double t) {
    const auto& r = *std::min_element(truth.begin(), truth.end(), [&](const auto& a, const auto& b) { return std::abs(a[0] - t) < std::abs(b[0] - t); });
    return Eigen::Vector3d(r[1] + std::cos(r[6]) * ext[0] - std::sin(r[6]) * ext[1], r[2] + std::sin(r[6]) * ext[0] + std::cos(r[6]) * ext[1], r[6]);
  };
  const auto rel = [](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    const double dx = b.x() - a.x(), dy = b.y() - a.y();
    return Eigen::Vector2d(std::cos(a.z()) * dx + std::sin(a.z()) * dy, -std::sin(a.z()) * dx + std::cos(a.z()) * dy);
  };
  const Eigen::Vector3d m0(nodes.front()[2], nodes.front()[3], nodes.front()[7]), m1(nodes.back()[2], nodes.back()[3], nodes.back()[7]);
  return (rel(m0, m1) - rel(sensor_at(nodes.front()[1]), sensor_at(nodes.back()[1]))).norm();
}

}  // namespace

TEST(LoopCloseCli, ATeachPassRoundTheLoopWorldClosesOnItselfAndTheEndNodeMeetsTheTruth) {
  tnr::test::TempDir dir;
  const auto d = dir.path();
  ASSERT_EQ(run_tnr("sim --world loop --pass teach --out " + q(d / "teach")).exit_code, 0);
  ASSERT_EQ(run_tnr("teach --lidar " + q(d / "teach/lidar.pcap") + " --base " + q(d / "teach/base.candump") + " --out " +
                    q(d / "dense.tnrmap")).exit_code, 0);
  const auto r = run_tnr("loopclose " + q(d / "dense.tnrmap") + " -o " + q(d / "closed.tnrmap") + " --report " +
                         q(d / "report.json") + " --plot " + q(d / "loops.png") + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  for (const char* k : {"loops_found", "loops_refused", "links", "iterations", "seconds", "correction_max_m", "final_cost"})
    EXPECT_TRUE(j.contains(k)) << k;
  EXPECT_GT(j["loops_found"].get<int>(), 0);
  EXPECT_EQ(j["links"].get<int>(), j["nodes"].get<int>() - 1 + j["loops_found"].get<int>());  // every consecutive pair + each loop
  EXPECT_LT(j["seconds"].get<double>(), 60.0);
  const auto report = nlohmann::json::parse(tnr::test::read_text(d / "report.json"));
  ASSERT_EQ(report["loops"].size(), j["loops_found"].get<std::size_t>() + j["loops_refused"].get<std::size_t>());
  for (const auto& l : report["loops"]) {
    EXPECT_LE(l["distance_m"].get<double>(), l["gate_m"].get<double>());
    if (!l["accepted"].get<bool>()) {
      EXPECT_FALSE(l["reason"].get<std::string>().empty());
    }
  }
  // The truth judges: the end node (back at the start) against where the lidar really was.
  ASSERT_EQ(run_tnr("inspect " + q(d / "dense.tnrmap") + " --nodes " + q(d / "before.csv")).exit_code, 0);
  ASSERT_EQ(run_tnr("inspect " + q(d / "closed.tnrmap") + " --nodes " + q(d / "after.csv")).exit_code, 0);
  const auto ext = nlohmann::json::parse(tnr::test::read_text(d / "teach/meta.json"))["lidar_extrinsic"].get<std::vector<double>>();
  const double before = end_error_m(d / "before.csv", d / "teach/groundtruth.csv", ext);
  const double after = end_error_m(d / "after.csv", d / "teach/groundtruth.csv", ext);
  std::printf("end node against the truth: %.3f m before, %.3f m after loop closing\n", before, after);
  EXPECT_LT(after, 0.05);
  EXPECT_LT(after, before / 3);
  // The closed map is a map like any other: it opens, and keeps its loop links in its metadata.
  const auto i = run_tnr("inspect " + q(d / "closed.tnrmap") + " --json");
  ASSERT_EQ(i.exit_code, 0) << i.err;
  const auto ij = nlohmann::json::parse(i.out);
  EXPECT_EQ(ij["nodes"], j["nodes"]);
  EXPECT_EQ(ij["metadata"]["extra.loopclose.loops_found"], std::to_string(j["loops_found"].get<int>()));
  EXPECT_EQ(tnr::test::read_text(d / "loops.png").substr(1, 3), "PNG");
}

TEST(LoopCloseCli, AMapThatIsNotAChainOrAMissingFileIsRefusedWithTheReason) {
  tnr::test::TempDir dir;
  const auto r = run_tnr("loopclose " + q(dir / "none.tnrmap") + " -o " + q(dir / "out.tnrmap"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("none.tnrmap"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "out.tnrmap"));
}
