// `tnr map export` (issue #16): the global elevation map of a real simulated teach pass along
// the `loop` world (20 s, ~15 m): its cells' CSV against the map's nodes and the simulator's
// flat ground, the picture with the trajectories, and the command's contract on bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "test_support.hpp"

namespace {

using tnr::test::q;
using tnr::test::run_tnr;

struct ExportCell {
  double x = 0, y = 0, height = 0;
  std::string cls;
  int fields = 0;
};

std::vector<ExportCell> read_export_cells(const std::filesystem::path& csv, std::string& header) {
  std::istringstream in(tnr::test::read_text(csv));
  std::getline(in, header);
  std::vector<ExportCell> cells;
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> f;
    std::stringstream ls(line);
    for (std::string part; std::getline(ls, part, ',');) f.push_back(part);
    ExportCell c;
    c.fields = static_cast<int>(f.size());
    if (f.size() >= 4) c.x = std::stod(f[0]), c.y = std::stod(f[1]), c.cls = f[2], c.height = std::stod(f[3]);
    cells.push_back(c);
  }
  return cells;
}

// The PNG's IHDR width and height.
std::pair<std::uint32_t, std::uint32_t> export_png_size(const std::vector<std::uint8_t>& png) {
  const auto be32 = [&](std::size_t at) {
    return (std::uint32_t{png[at]} << 24) | (std::uint32_t{png[at + 1]} << 16) | (std::uint32_t{png[at + 2]} << 8) | png[at + 3];
  };
  return png.size() > 24 ? std::pair{be32(16), be32(20)} : std::pair<std::uint32_t, std::uint32_t>{0, 0};
}

}  // namespace

// One teach pass and its export, shared by the tests (the simulation is most of the time).
class MapExportCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new tnr::test::TempDir();
    const auto d = dir_->path();
    const auto taught = tnr::test::simulate_and_teach(d, "loop", 20, "dense.tnrmap");
    ASSERT_EQ(taught.exit_code, 0) << taught.err;
    ASSERT_EQ(run_tnr("inspect " + q(d / "dense.tnrmap") + " --nodes " + q(d / "nodes.csv")).exit_code, 0);
    const auto r = run_tnr("map export " + q(d / "dense.tnrmap") + " --out " + q(d / "grid.csv") + " --png " + q(d / "map.png") +
                           " --chain " + q(d / "dense.tnrmap") + " --odometry " + q(d / "teach/base.candump") + " --json");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    json_ = new nlohmann::json(nlohmann::json::parse(r.out));
  }
  static void TearDownTestSuite() {
    delete json_;
    delete dir_;
    json_ = nullptr;
    dir_ = nullptr;
  }
  static std::filesystem::path path(const char* name) { return dir_->path() / name; }
  static tnr::test::TempDir* dir_;
  static nlohmann::json* json_;
};
tnr::test::TempDir* MapExportCli::dir_ = nullptr;
nlohmann::json* MapExportCli::json_ = nullptr;

TEST_F(MapExportCli, TheCsvHasOneRowPerObservedCellOfAKnownClassAndTheJsonCountsThem) {
  ASSERT_NE(json_, nullptr);
  const nlohmann::json& j = *json_;
  for (const char* k : {"nodes", "cells", "resolution_m", "size_m", "classes", "seconds", "out", "png", "resolution_from"})
    EXPECT_TRUE(j.contains(k)) << k;
  std::string header;
  const auto cells = read_export_cells(path("grid.csv"), header);
  EXPECT_EQ(header, "x,y,class,height,variance,lowest,mean,spread,min_z,max_z,count,intervals");  // as tnr elevation
  ASSERT_EQ(cells.size(), j["cells"].get<std::size_t>());
  const std::set<std::string> known = {"unknown", "traversable", "above", "vertical", "gap", "edge"};
  std::map<std::string, std::size_t> counted;
  for (const auto& c : cells) {
    ASSERT_EQ(c.fields, 12);
    ASSERT_TRUE(known.count(c.cls)) << c.cls;
    ++counted[c.cls];
  }
  for (const auto& [cls, n] : j["classes"].items()) EXPECT_EQ(counted[cls], n.get<std::size_t>()) << cls;
  EXPECT_GT(counted["traversable"], cells.size() / 4);  // a flat world: mostly ground
  EXPECT_GT(counted["vertical"], 0u);                   // and its walls
  const auto nodes = tnr::test::read_numeric_csv(path("nodes.csv"));
  EXPECT_EQ(j["nodes"].get<std::size_t>(), nodes.size());
  // The grid holds the route's box and the margin, its cells not finer than the local maps'
  // voxel (the shipped icp.yaml's 0.25 m, stored in the map): finer cells leave empty rows.
  EXPECT_EQ(j["resolution_m"].get<double>(), 0.25);
  EXPECT_EQ(j["resolution_from"], "voxel");
  const double box = std::max(j["route_box_m"][0].get<double>(), j["route_box_m"][1].get<double>());
  EXPECT_GT(box, 10.0);
  EXPECT_GE(j["size_m"].get<double>(), box + 2 * j["margin_m"].get<double>());
  EXPECT_EQ(j["inserted"].get<std::size_t>() + j["outside_grid"].get<std::size_t>() + j["invalid"].get<std::size_t>(),
            j["points"].get<std::size_t>());  // no point lost to the sensor's range filter
  EXPECT_LT(j["seconds"].get<double>(), 20.0);
}

TEST_F(MapExportCli, TheCellsCoverEveryNodeAndTheGroundNearTheRouteIsTheSimulatedFlatGround) {
  ASSERT_NE(json_, nullptr);
  std::string header;
  const auto cells = read_export_cells(path("grid.csv"), header);
  const auto nodes = tnr::test::read_numeric_csv(path("nodes.csv"));  // id,t,x,y,z,roll,pitch,yaw (sensor)
  const auto truth = tnr::test::read_numeric_csv(path("teach/groundtruth.csv"));  // t,x,y,z (base on the ground)
  const auto ext = nlohmann::json::parse(tnr::test::read_text(path("teach/meta.json")))["lidar_extrinsic"].get<std::vector<double>>();
  ASSERT_FALSE(nodes.empty());
  ASSERT_FALSE(truth.empty());
  // Every node's position has an observed cell within one local-map voxel (icp.yaml's 0.25 m:
  // a node keeps one point per voxel, their centroid, so 10 cm cells between them stay empty)...
  const auto covers_every_node = [&](const std::vector<ExportCell>& grid, double radius) {
    for (const auto& n : nodes) {
      const bool covered = std::any_of(grid.begin(), grid.end(), [&](const ExportCell& c) { return std::hypot(c.x - n[2], c.y - n[3]) <= radius; });
      EXPECT_TRUE(covered) << "node " << n[0] << " at " << n[2] << ", " << n[3] << " (radius " << radius << " m)";
    }
  };
  covers_every_node(cells, 0.25);
  // ... and within one cell at cells of the voxel's size.
  const auto coarse = run_tnr("map export " + q(path("dense.tnrmap")) + " --out " + q(path("coarse.csv")) + " --png " +
                              q(path("coarse.png")) + " --resolution 0.25 --json");
  ASSERT_EQ(coarse.exit_code, 0) << coarse.err;
  EXPECT_EQ(nlohmann::json::parse(coarse.out)["resolution_from"], "option");
  std::string coarse_header;
  covers_every_node(read_export_cells(path("coarse.csv"), coarse_header), 0.25);
  // The map frame's origin is the base on the ground at the start (node 0's sensor is the
  // extrinsic's height above it); the loop world's ground is flat at 0 in the world, so 0 in the
  // map frame too. Near the start, where teach's chain has not drifted: the ground within 1 m
  // of the first 3 m of nodes is at 0 within a few cm.
  EXPECT_NEAR(nodes.front()[4] - ext[2], truth.front()[3], 0.01);
  std::vector<double> start, under;
  for (const auto& c : cells) {
    if (c.cls != "traversable") continue;
    double best = 1e9;
    const std::vector<double>* nearest = nullptr;
    for (const auto& n : nodes)
      if (const double d = std::hypot(c.x - n[2], c.y - n[3]); d < best) best = d, nearest = &n;
    if (best > 1.0) continue;
    const auto& n = *nearest;
    if (std::hypot(n[2] - nodes.front()[2], n[3] - nodes.front()[3]) < 3.0) start.push_back(c.height);
    // Everywhere along the route: the ground under the nearest node, as its own pose puts it.
    under.push_back(c.height - (n[4] - ext[2]));
  }
  ASSERT_GT(start.size(), 50u);
  ASSERT_GT(under.size(), 500u);
  std::sort(start.begin(), start.end());
  EXPECT_NEAR(start[start.size() / 2], 0.0, 0.03);
  for (const double h : start) EXPECT_NEAR(h, 0.0, 0.10);
  const auto within_5cm = std::count_if(under.begin(), under.end(), [](double v) { return std::abs(v) < 0.05; });
  EXPECT_GT(static_cast<double>(within_5cm) / static_cast<double>(under.size()), 0.95);
}

TEST_F(MapExportCli, ThePictureHasTheGridsSizeAndShowsTheChainAndTheOdometryWhenGiven) {
  ASSERT_NE(json_, nullptr);
  const auto with = tnr::test::read_bytes(path("map.png"));
  ASSERT_GT(with.size(), 100u);
  EXPECT_EQ(std::string(with.begin() + 1, with.begin() + 4), "PNG");
  const int n = (*json_)["cells_per_side"].get<int>();
  const int px = std::max(1, 800 / n), side = n * px;
  EXPECT_EQ(export_png_size(with), (std::pair<std::uint32_t, std::uint32_t>(side + 150 + 20, side + 20)));
  // The odometry, aligned at node 0, ends near the last node (the simulated wheels do not slip).
  const auto& odo = (*json_)["odometry"];
  EXPECT_GT(odo["samples"].get<int>(), 100);
  EXPECT_LT(odo["last_node_gap_m"].get<double>(), 0.5);
  EXPECT_EQ((*json_)["chain"]["nodes"], (*json_)["nodes"]);
  const auto r = run_tnr("map export " + q(path("dense.tnrmap")) + " --out " + q(path("plain.csv")) + " --png " + q(path("plain.png")) + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_TRUE(j["chain"].is_null());
  EXPECT_TRUE(j["odometry"].is_null());
  EXPECT_EQ(j["cells"], (*json_)["cells"]);  // the trajectories are drawn, not mapped
  EXPECT_EQ(tnr::test::read_text(path("plain.csv")), tnr::test::read_text(path("grid.csv")));
  const auto plain = tnr::test::read_bytes(path("plain.png"));
  EXPECT_EQ(export_png_size(plain), export_png_size(with));
  EXPECT_NE(plain, with);
}

TEST_F(MapExportCli, AMissingOrDamagedMapExitsTwoNamingItAndWritesNothing) {
  tnr::test::TempDir dir;
  const auto d = dir.path();
  auto r = run_tnr("map export " + q(d / "none.tnrmap") + " --out " + q(d / "g.csv") + " --png " + q(d / "m.png"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("tnr map export: "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("none.tnrmap"), std::string::npos) << r.err;
  auto bytes = tnr::test::read_bytes(path("dense.tnrmap"));
  bytes.resize(bytes.size() / 3);
  tnr::test::write_bytes(d / "cut.tnrmap", bytes);
  r = run_tnr("map export " + q(d / "cut.tnrmap") + " --out " + q(d / "g.csv") + " --png " + q(d / "m.png"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("cut.tnrmap"), std::string::npos) << r.err;
  r = run_tnr("map export " + q(path("dense.tnrmap")) + " --out " + q(d / "g.csv") + " --png " + q(d / "m.png") + " --chain " +
              q(d / "cut.tnrmap"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("cut.tnrmap"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(d / "g.csv"));
  EXPECT_FALSE(std::filesystem::exists(d / "m.png"));
}

TEST_F(MapExportCli, AnUnwritableOutputOrABadResolutionIsRefusedBeforeTheWork) {
  tnr::test::TempDir dir;
  const auto d = dir.path();
  const std::string map = q(path("dense.tnrmap"));
  auto r = run_tnr("map export " + map + " --out " + q(d / "no/such/folder/g.csv") + " --png " + q(d / "m.png"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("no/such/folder"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(d / "m.png"));
  r = run_tnr("map export " + map + " --out " + q(d / "g.csv") + " --png " + q(d / "m.png") + " --resolution nan");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err.rfind("tnr map export: ", 0), 0u) << r.err;
  EXPECT_NE(r.err.find("--resolution"), std::string::npos) << r.err;
  r = run_tnr("map export " + map + " --out " + q(d / "g.csv") + " --png " + q(d / "m.png") + " --resolution 0.01");
  EXPECT_EQ(r.exit_code, 2);
  // A resolution too fine for the route and its margin: more than 4000 cells a side, refused
  // with the resolution that would fit (and nothing allocated).
  r = run_tnr("map export " + map + " --out " + q(d / "g.csv") + " --png " + q(d / "m.png") + " --resolution 0.05 --margin 100");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("4000"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(d / "g.csv"));
  // `map` alone is not a command.
  EXPECT_EQ(run_tnr("map").exit_code, 2);
}
