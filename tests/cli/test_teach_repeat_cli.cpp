// tnr teach / prune / repeat / eval end to end on simulated passes, through the CLI contracts
// (flags, JSON fields, TRAJ.csv columns, exit codes), as a user's script would drive them.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <Eigen/Geometry>
#include <sstream>
#include <tuple>
#include <nlohmann/json.hpp>

#include "test_support.hpp"

namespace {

using tnr::test::run_tnr;
using tnr::test::TempDir;

nlohmann::json json_of(const tnr::test::CommandResult& r) { return nlohmann::json::parse(r.out); }

class TeachRepeatCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir();
    const std::string d = dir_->path().string();
    auto r = run_tnr("sim --world hallway --pass teach --seconds 10 --out " + d + "/teach");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    r = run_tnr("sim --world hallway --pass repeat --offset 0.5 --seconds 10 --out " + d + "/repeat");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    teach_ = new tnr::test::CommandResult(run_tnr("teach --lidar pcap://" + d + "/teach/lidar.pcap --base candump://" + d +
                                                  "/teach/base.candump --out " + d + "/dense.tnrmap --json"));
  }
  static void TearDownTestSuite() {
    delete teach_;
    delete dir_;
  }
  static std::string d() { return dir_->path().string(); }
  static TempDir* dir_;
  static tnr::test::CommandResult* teach_;
};
TempDir* TeachRepeatCli::dir_ = nullptr;
tnr::test::CommandResult* TeachRepeatCli::teach_ = nullptr;

TEST_F(TeachRepeatCli, TeachWritesADenseMapThatInspectDescribes) {
  ASSERT_EQ(teach_->exit_code, 0) << teach_->err;
  const auto t = json_of(*teach_);
  EXPECT_GT(t["nodes"].get<int>(), 20);
  EXPECT_EQ(t["edges"].get<int>(), t["nodes"].get<int>() - 1);
  EXPECT_EQ(t["odometry_only"].get<int>(), 0);
  const auto r = run_tnr("inspect " + d() + "/dense.tnrmap --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = json_of(r);
  EXPECT_EQ(j["nodes"], t["nodes"]);
  EXPECT_GE(j["spacing_min_m"].get<double>(), 0.2 - 1e-9);  // config: a node every 0.2 m
  EXPECT_LT(j["spacing_max_m"].get<double>(), 0.35);
  EXPECT_LT(j["bytes_per_node"].get<double>(), 1e6 / 4);  // seed 000: ~1 MB per node

  // --nodes: each node's T_map_sensor at its scan time, comparable with the truth: relative to
  // the first node, every node is where the simulated lidar was (base truth x extrinsic).
  ASSERT_EQ(run_tnr("inspect " + d() + "/dense.tnrmap --nodes " + d() + "/nodes.csv").exit_code, 0);
  const auto pose = [](double x, double y, double z, double roll, double pitch, double yaw) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                  Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX())).toRotationMatrix();
    T.translation() = Eigen::Vector3d(x, y, z);
    return T;
  };
  EXPECT_EQ(tnr::test::read_text(d() + "/nodes.csv").substr(0, 26), "id,t,x,y,z,roll,pitch,yaw\n");
  const auto nodes = tnr::test::read_numeric_csv(d() + "/nodes.csv");
  const auto truth = tnr::test::read_numeric_csv(d() + "/teach/groundtruth.csv");
  ASSERT_EQ(nodes.size(), t["nodes"].get<std::size_t>());
  const auto ext = json_of({0, tnr::test::read_text(d() + "/teach/meta.json"), ""})["lidar_extrinsic"].get<std::vector<double>>();
  const Eigen::Isometry3d T_base_sensor = pose(ext[0], ext[1], ext[2], ext[3], ext[4], ext[5]);
  const auto true_sensor = [&](double t_s) {
    const auto it = std::min_element(truth.begin(), truth.end(), [&](const auto& a, const auto& b) {
      return std::abs(a[0] - t_s) < std::abs(b[0] - t_s);
    });
    return pose((*it)[1], (*it)[2], (*it)[3], (*it)[4], (*it)[5], (*it)[6]) * T_base_sensor;
  };
  const auto map_pose = [&](const std::vector<double>& n) { return pose(n[2], n[3], n[4], n[5], n[6], n[7]); };
  double worst_m = 0, worst_rad = 0;
  for (const auto& n : nodes) {
    const Eigen::Isometry3d m = map_pose(nodes[0]).inverse() * map_pose(n);
    const Eigen::Isometry3d g = true_sensor(nodes[0][1]).inverse() * true_sensor(n[1]);
    worst_m = std::max(worst_m, (m.translation() - g.translation()).norm());
    worst_rad = std::max(worst_rad, Eigen::AngleAxisd(m.linear().transpose() * g.linear()).angle());
  }
  std::printf("nodes against the truth: worst %.3f m, %.4f rad over %zu nodes\n", worst_m, worst_rad, nodes.size());
  // Measured 0.122 m and 0.88 deg over the 32 nodes: the teach chain's own drift in a hallway
  // (it slides along the walls). A wrong time base or angle convention is metres and radians off.
  EXPECT_LT(worst_m, 0.2);
  EXPECT_LT(worst_rad, 1.5 * M_PI / 180);
  EXPECT_GE(nodes.front()[1], truth.front()[0]);  // node times on the capture's record clock
  EXPECT_LE(nodes.back()[1], truth.back()[0]);
}

TEST_F(TeachRepeatCli, PrunedMapStillLocalisesTheRepeatAtItsOffset) {
  ASSERT_EQ(teach_->exit_code, 0) << teach_->err;
  // 6 disturbances instead of 25 keep the test short; the path through LOCALISES is the same.
  auto p = run_tnr("prune " + d() + "/dense.tnrmap -o " + d() + "/pruned.tnrmap --samples 6 --threads 2 --json");
  ASSERT_EQ(p.exit_code, 0) << p.err;
  const auto pj = json_of(p);
  EXPECT_LE(pj["nodes_after"].get<int>(), pj["nodes_before"].get<int>());
  // The pruned map keeps the route as taught for cross-track, one stretch per kept node: the node,
  // then every dense node up to the next kept one (that one seen from here too).
  const auto dense = json_of(run_tnr("inspect " + d() + "/dense.tnrmap --json"));
  const auto pruned = json_of(run_tnr("inspect " + d() + "/pruned.tnrmap --json"));
  EXPECT_EQ(dense["taught_path_points"].get<int>(), 0);
  EXPECT_EQ(dense["taught_path_spans"].get<int>(), 0);
  EXPECT_EQ(pruned["taught_path_points"].get<int>(), pj["nodes_before"].get<int>() + pj["nodes_after"].get<int>() - 1);
  EXPECT_EQ(pruned["taught_path_spans"].get<int>(), pj["nodes_after"].get<int>());
  // Pruned again, the map keeps that route, as one stretch (its stretches' nodes may be gone).
  const auto again = run_tnr("prune " + d() + "/pruned.tnrmap -o " + d() + "/again.tnrmap --samples 4 --json");
  ASSERT_EQ(again.exit_code, 0) << again.err;
  const auto twice = json_of(run_tnr("inspect " + d() + "/again.tnrmap --json"));
  EXPECT_EQ(twice["taught_path_points"], pruned["taught_path_points"]);
  EXPECT_EQ(twice["taught_path_spans"].get<int>(), 0);
  auto r = run_tnr("repeat --map " + d() + "/pruned.tnrmap --lidar pcap://" + d() + "/repeat/lidar.pcap --base candump://" + d() +
                   "/repeat/base.candump --out " + d() + "/traj.csv --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto rj = json_of(r);
  EXPECT_GE(rj["localised_fraction"].get<double>(), 0.98);
  const std::string traj = tnr::test::read_text(dir_->path() / "traj.csv");
  EXPECT_EQ(traj.rfind("t,node,localised,x,y,z,roll,pitch,yaw,cross_track,along_track", 0), 0u);
  auto e = run_tnr("eval --traj " + d() + "/traj.csv --map " + d() + "/pruned.tnrmap --truth " + d() +
                   "/repeat/groundtruth.csv --teach-truth " + d() + "/teach/groundtruth.csv --json --rows " + d() +
                   "/rows.csv");
  ASSERT_EQ(e.exit_code, 0) << e.err;
  const auto ej = json_of(e);
  EXPECT_NEAR(ej["true_cross_track_mean_m"].get<double>(), 0.5, 0.05);
  // --rows: one row per TRAJ.csv row, whose errors the summary's are made of.
  {
    std::istringstream rows(tnr::test::read_text(dir_->path() / "rows.csv"));
    std::string line;
    std::getline(rows, line);
    EXPECT_EQ(line.rfind("t,node,localised,position_error_m,yaw_error_rad,cross_track_error_m,true_cross_track_m", 0), 0u);
    int n = 0, localised = 0;
    double pos_max = 0, ct_max = 0;
    while (std::getline(rows, line)) {
      ++n;
      double t = 0, pos = 0, yaw = 0, ct = 0;
      unsigned node = 0;
      int loc = 0;
      if (std::sscanf(line.c_str(), "%lf,%u,%d,%lf,%lf,%lf", &t, &node, &loc, &pos, &yaw, &ct) == 6 && loc == 1) {
        ++localised;
        pos_max = std::max(pos_max, pos);
        ct_max = std::max(ct_max, ct);
      }
    }
    EXPECT_EQ(n, ej["scans"].get<int>());
    EXPECT_EQ(localised, ej["localised"].get<int>());
    EXPECT_NEAR(pos_max, ej["position_error_max_m"].get<double>(), 1e-5);
    EXPECT_NEAR(ct_max, ej["cross_track_error_max_m"].get<double>(), 1e-5);
  }
  EXPECT_LT(ej["cross_track_error_mean_m"].get<double>(), 0.05);  // the issue: within 5 cm
  EXPECT_LT(ej["cross_track_error_max_m"].get<double>(), 0.10);
  EXPECT_EQ(ej["wrong"].get<int>(), 0);
}

// Ctrl-C ends a replayed teach early: with --keep-partial, the way an operator ends a live one
// (replayed at its recorded pace, as a live pass arrives), SIGINT after 5 s of the 10 s route
// commits the nodes so far as a valid map; a repeat stopped the same way keeps every TRAJ.csv
// row written and exits 1 (a replay that did not reach its end: test_pass_integrity_cli.cpp).
TEST_F(TeachRepeatCli, CtrlCWithKeepPartialCommitsTheRouteSoFar) {
  ASSERT_EQ(teach_->exit_code, 0) << teach_->err;
  const int full_nodes = json_of(*teach_)["nodes"].get<int>();
  const auto start = std::chrono::steady_clock::now();
  // 5 s of the 10 s capture at its recorded pace: under ASan, beside other tests on two cores,
  // 3 s was once only 5 scans and 1 node (the start-up alone takes a second there).
  auto r = tnr::test::run_shell("timeout --preserve-status -s INT 5 " + tnr::test::quoted_tnr_path() + " teach --lidar pcap://" +
                                d() + "/teach/lidar.pcap --base candump://" + d() + "/teach/base.candump --out " + d() +
                                "/partial.tnrmap --speed 1 --json --keep-partial");
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_LT(took, 9.5);  // the 10 s capture was not played to its end
  const auto t = json_of(r);
  EXPECT_TRUE(t["stopped"].get<bool>());
  EXPECT_FALSE(t["complete"].get<bool>());
  EXPECT_GE(t["nodes"].get<int>(), 2);
  EXPECT_LT(t["nodes"].get<int>(), full_nodes);
  const auto i = run_tnr("inspect " + d() + "/partial.tnrmap --json");
  ASSERT_EQ(i.exit_code, 0) << i.err;
  EXPECT_EQ(json_of(i)["nodes"], t["nodes"]);

  r = tnr::test::run_shell("timeout --preserve-status -s INT 5 " + tnr::test::quoted_tnr_path() + " repeat --map " + d() +
                           "/dense.tnrmap --lidar pcap://" + d() + "/repeat/lidar.pcap --base candump://" + d() +
                           "/repeat/base.candump --out " + d() + "/partial.csv --speed 1 --json");
  ASSERT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("stopped by a signal"), std::string::npos) << r.err;
  const auto j = json_of(r);
  EXPECT_TRUE(j["stopped"].get<bool>());
  EXPECT_GT(j["scans"].get<int>(), 5);
  EXPECT_LT(j["scans"].get<int>(), 100);  // 10 Hz for 10 s
  const std::string csv = tnr::test::read_text(dir_->path() / "partial.csv");
  EXPECT_EQ(static_cast<int>(std::count(csv.begin(), csv.end(), '\n')), j["scans"].get<int>() + 1);  // header + a row a scan
}

// Teach's tilt held to the lidar's accelerometers (teach.gravity): on the flat loop world the
// truth has no roll or pitch, and 30 s of chain stay within 0.5 deg of level and 0.2 m of
// height; with the hold off (gain 0) the same pass drifts 1.6 deg in pitch and 0.38 m.
TEST(TeachGravity, TheFlatLoopWorldsChainStaysLevelHeldToGravityAndDriftsWithoutIt) {
  TempDir dir;
  const std::string d = dir.path().string();
  ASSERT_EQ(run_tnr("sim --world loop --seconds 30 --out " + d + "/teach").exit_code, 0);
  std::filesystem::create_directories(dir / "off");
  for (const char* f : {"icp.yaml", "elevation.yaml"})
    std::filesystem::copy_file(std::filesystem::path(tnr::test::config_dir()) / f, dir / "off" / f);
  std::string yaml = tnr::test::read_text(std::filesystem::path(tnr::test::config_dir()) / "teach_repeat.yaml");
  const std::size_t at = yaml.find("    gain: 0.05");
  ASSERT_NE(at, std::string::npos);
  yaml.replace(at, 14, "    gain: 0.0 ");
  tnr::test::write_text(dir / "off" / "teach_repeat.yaml", yaml);
  auto tilt = [&](const std::string& name, const std::string& extra) {
    const auto r = run_tnr("teach --lidar " + d + "/teach/lidar.pcap --base " + d + "/teach/base.candump --out " + d + "/" + name +
                           ".tnrmap --json " + extra);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(run_tnr("inspect " + d + "/" + name + ".tnrmap --nodes " + d + "/" + name + ".csv").exit_code, 0);
    double worst = 0, z_lo = 1e9, z_hi = -1e9;
    for (const auto& n : tnr::test::read_numeric_csv(dir / (name + ".csv"))) {  // id,t,x,y,z,roll,pitch,yaw
      worst = std::max({worst, std::abs(n[5]), std::abs(n[6])});
      z_lo = std::min(z_lo, n[4]), z_hi = std::max(z_hi, n[4]);
    }
    return std::tuple{worst * 180 / M_PI, z_hi - z_lo, json_of(r)["gravity_corrections"].get<int>()};
  };
  const auto [held, held_z, corrections] = tilt("held", "");
  const auto [drifted, drifted_z, none] = tilt("free", "--config " + d + "/off/teach_repeat.yaml");
  EXPECT_LT(held, 0.5);
  EXPECT_LT(held_z, 0.2);
  EXPECT_GT(corrections, 200);  // of ~300 scans: not while turning or changing speed
  EXPECT_EQ(none, 0);
  EXPECT_GT(drifted, 2 * held);
  EXPECT_GT(drifted_z, 2 * held_z);
}

TEST(TeachRepeatFar, AnOffsetFarOutsideTheToleranceIsReportedLostNeverWrong) {
  TempDir dir;
  const std::string d = dir.path().string();
  ASSERT_EQ(tnr::test::simulate_and_teach(dir.path(), "terrace", 4, "m.tnrmap").exit_code, 0);
  ASSERT_EQ(run_tnr("sim --world terrace --pass repeat --offset 2.5 --seconds 2 --out " + d + "/repeat").exit_code, 0);
  auto r = run_tnr("repeat --map " + d + "/m.tnrmap --lidar " + d + "/repeat/lidar.pcap --base " + d + "/repeat/base.candump --out " + d +
                   "/traj.csv --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(json_of(r)["localised"].get<int>(), 0);
  EXPECT_GT(json_of(r)["lost"].get<int>(), 0);
  auto e = run_tnr("eval --traj " + d + "/traj.csv --map " + d + "/m.tnrmap --truth " + d + "/repeat/groundtruth.csv --teach-truth " + d +
                   "/teach/groundtruth.csv --json");
  ASSERT_EQ(e.exit_code, 0) << e.err;
  EXPECT_EQ(json_of(e)["wrong"].get<int>(), 0);
}

TEST(TeachRepeatInput, BadInputIsRefusedWithExitTwoAndTheOldMapSurvives) {
  TempDir dir;
  const std::string d = dir.path().string();
  tnr::test::write_text(dir / "old.tnrmap", "previous");
  auto r = run_tnr("teach --lidar " + d + "/missing.pcap --base " + d + "/missing.candump --out " + d + "/old.tnrmap");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("tnr teach:"), std::string::npos);
  EXPECT_EQ(tnr::test::read_text(dir / "old.tnrmap"), "previous");
  r = run_tnr("repeat --map " + d + "/old.tnrmap --lidar x.pcap --base y.candump --out " + d + "/t.csv");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("tnr repeat:"), std::string::npos);
  tnr::test::write_text(dir / "t.csv", "a,b\n1,2\n");
  tnr::test::write_text(dir / "g.csv", "t,x,y,z,roll,pitch,yaw\n0,0,0,0,0,0,0\n1,1,0,0,0,0,0\n");
  r = run_tnr("eval --traj " + d + "/t.csv --map " + d + "/old.tnrmap --truth " + d + "/g.csv --teach-truth " + d + "/g.csv");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("not a TRAJ.csv"), std::string::npos);
  // A row whose node is not a node id (NaN: a cast of it was undefined) is refused with its row.
  tnr::test::write_text(dir / "t.csv",
                        "t,node,localised,x,y,z,roll,pitch,yaw,cross_track,along_track,state,inlier_ratio,residual,icp_status,"
                        "iterations,degeneracy,map_x,map_y,map_yaw,scan_ms,reason\n"
                        "0.5,nan,1,0,0,0,0,0,0,0,0,repeating,1,0,converged,3,1,0,0,0,1,\n");
  r = run_tnr("eval --traj " + d + "/t.csv --map " + d + "/old.tnrmap --truth " + d + "/g.csv --teach-truth " + d + "/g.csv");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("t.csv:2: node is not a node id"), std::string::npos) << r.err;
}

}  // namespace
