// `tnr prune`: the JSON contract, the pruned map (kept nodes, compounded edges, metadata and
// parameters recorded), the report and the plot, --study, and the exit codes.
#include <gtest/gtest.h>

#include <algorithm>
#include <sstream>
#include <nlohmann/json.hpp>

#include "../unit/prune_sim_map.hpp"
#include "test_support.hpp"
#include "tnr/mapping/map_store.hpp"

namespace tnr {
namespace {

// A small dense map of the terrace written as teach would: ids 100, 101, ... (not indices, so
// the CLI is seen to use ids), true poses, true edges.
void write_dense(const std::filesystem::path& file, std::size_t nodes) {
  testing::SimMapOptions o;
  o.world = "terrace";
  o.nodes = nodes;
  o.start_m = 4.0;
  o.voxel_m = 0.5;  // coarse and small: the contract is under test, not the ICP (test_prune.cpp)
  o.azimuth_step_deg = 0.8;
  o.max_range_m = 50.0;
  const auto sim = testing::make_sim_dense_map(o);
  mapping::TopometricMap map;
  map.metadata.teach_date = "2026-12-14T10:31:00Z";
  map.metadata.extra["world"] = "terrace";
  for (std::size_t i = 0; i < nodes; ++i) {
    mapping::MapNode n;
    n.id = static_cast<std::uint32_t>(100 + i);
    n.time_s = static_cast<double>(i);
    n.pose = sim.poses[i];
    n.local_map = sim.clouds[i];
    map.nodes.push_back(std::move(n));
  }
  for (std::size_t i = 0; i + 1 < nodes; ++i)
    map.edges.push_back({static_cast<std::uint32_t>(100 + i), static_cast<std::uint32_t>(101 + i), sim.edges[i].T,
                         sim.edges[i].covariance});
  ASSERT_TRUE(mapping::write_map(file, map).ok());
}

class PruneCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new test::TempDir();
    write_dense(*dir_ / "dense.tnrmap", 12);
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  static std::string dense() { return (*dir_ / "dense.tnrmap").string(); }
  static test::TempDir* dir_;
};
test::TempDir* PruneCli::dir_ = nullptr;

// Few samples: these tests are about the command's contract, not the verdicts.
TEST_F(PruneCli, JsonReportPlotAndThePrunedMap) {
  const auto out = *dir_ / "pruned.tnrmap", report = *dir_ / "r.json", plot = *dir_ / "p.png";
  const auto r = test::run_tnr("prune " + dense() + " -o " + out.string() + " --samples 6 --max-reach 5 --threads 2 --json --report " +
                               report.string() + " --plot " + plot.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  for (const char* key : {"nodes_before", "nodes_after", "fraction_kept", "icp_calls", "seconds", "spacing_before_m",
                          "spacing_after_m", "kept_ids", "graph_edges", "pairs_tested"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_EQ(j["nodes_before"], 12);
  const int after = j["nodes_after"];
  EXPECT_GE(after, 2);
  EXPECT_LE(after, 12);
  EXPECT_NEAR(j["fraction_kept"].get<double>(), after / 12.0, 1e-12);
  EXPECT_NEAR(j["spacing_before_m"].get<double>(), 0.2, 1e-3);
  EXPECT_NEAR(j["spacing_after_m"].get<double>(), 0.2 * 11 / (after - 1), 1e-3);
  EXPECT_GT(j["icp_calls"].get<int>(), 0);
  EXPECT_EQ(j["kept_ids"].front(), 100);
  EXPECT_EQ(j["kept_ids"].back(), 111);

  mapping::TopometricMap pruned;
  ASSERT_TRUE(mapping::read_map(out, pruned).ok());
  ASSERT_EQ(pruned.nodes.size(), static_cast<std::size_t>(after));
  ASSERT_EQ(pruned.edges.size(), static_cast<std::size_t>(after - 1));
  EXPECT_EQ(pruned.metadata.teach_date, "2026-12-14T10:31:00Z");
  EXPECT_EQ(pruned.metadata.extra.at("world"), "terrace");
  EXPECT_EQ(pruned.metadata.extra.at("prune.samples"), "6");
  EXPECT_EQ(pruned.metadata.extra.at("prune.eps_pos"), "0.20000000000000001");
  EXPECT_EQ(pruned.metadata.extra.at("prune.nodes_before"), "12");
  EXPECT_EQ(pruned.metadata.extra.at("prune.kept_ids").substr(0, 4), "100,");
  // Each compounded edge takes kept node a to kept node b as the poses do.
  for (const auto& e : pruned.edges) {
    const auto& a = *std::find_if(pruned.nodes.begin(), pruned.nodes.end(), [&](auto& n) { return n.id == e.from; });
    const auto& b = *std::find_if(pruned.nodes.begin(), pruned.nodes.end(), [&](auto& n) { return n.id == e.to; });
    EXPECT_LT(((a.pose.inverse() * b.pose).matrix() - e.T_from_to.matrix()).norm(), 1e-9);
  }

  const auto rep = nlohmann::json::parse(test::read_text(report));
  ASSERT_TRUE(rep.contains("pairs"));
  EXPECT_EQ(rep["pairs"].size(), j["pairs_tested"].get<std::size_t>());
  const auto& p0 = rep["pairs"][0];
  EXPECT_EQ(p0["k"], 100);
  EXPECT_EQ(p0["l"], 101);
  for (const char* key : {"localises", "max_e_t", "max_e_r", "min_inlier_ratio", "icp_calls"})
    EXPECT_TRUE(p0.contains(key)) << key;
  EXPECT_EQ(rep["kept_ids"], j["kept_ids"]);
  // The shipped icp.yaml's minimum inlier ratio: recorded, and no localising pair below it.
  EXPECT_EQ(pruned.metadata.extra.at("prune.min_inlier_ratio"), "0.84999999999999998");
  EXPECT_EQ(j["parameters"]["min_inlier_ratio"], 0.85);
  for (const auto& p : rep["pairs"])
    if (p["localises"].get<bool>()) {
      EXPECT_GE(p["min_inlier_ratio"].get<double>(), 0.85) << p.dump();
    }
  const auto png = test::read_bytes(plot);
  ASSERT_GT(png.size(), 8u);
  EXPECT_EQ(png[1], 'P');
}

// --min-inlier-ratio makes LOCALISES stricter, never looser: with 0 (the seed's eq. 8 alone)
// some pair localises below 0.99, and with 0.99 none does and no fewer nodes are kept.
TEST_F(PruneCli, MinInlierRatioFailsPairsRepeatWouldRefuse) {
  const auto run = [&](const char* ratio, const char* name) {
    const auto report = *dir_ / (std::string(name) + ".json");
    const auto r = test::run_tnr("prune " + dense() + " -o " + (*dir_ / (std::string(name) + ".tnrmap")).string() +
                                 " --samples 4 --max-reach 6 --threads 2 --json --min-inlier-ratio " + ratio +
                                 " --report " + report.string());
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return std::make_pair(nlohmann::json::parse(r.out), nlohmann::json::parse(test::read_text(report)));
  };
  const auto [loose, loose_report] = run("0", "loose");
  const auto [strict, strict_report] = run("0.99", "strict");
  EXPECT_EQ(loose["parameters"]["min_inlier_ratio"], 0.0);
  EXPECT_EQ(strict["parameters"]["min_inlier_ratio"], 0.99);
  std::size_t below = 0;
  for (const auto& p : loose_report["pairs"])
    below += p["localises"].get<bool>() && p["min_inlier_ratio"].get<double>() < 0.99;
  EXPECT_GT(below, 0u);
  for (const auto& p : strict_report["pairs"])
    if (p["localises"].get<bool>()) {
      EXPECT_GE(p["min_inlier_ratio"].get<double>(), 0.99) << p.dump();
    }
  EXPECT_GE(strict["nodes_after"].get<int>(), loose["nodes_after"].get<int>());
  EXPECT_EQ(test::run_tnr("prune " + dense() + " -o x.tnrmap --min-inlier-ratio 1.5").exit_code, 2);
}

TEST_F(PruneCli, StudyWritesFig6Csv) {
  const auto csv = *dir_ / "study.csv", plot = *dir_ / "study.png";
  const auto r = test::run_tnr("prune " + dense() + " --study 103 --repeats 3 --study-pairs 4 --study-out " +
                               csv.string() + " --plot " + plot.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string text = test::read_text(csv);
  EXPECT_EQ(text.substr(0, text.find('\n')), "reference_id,node_id,distance_m,repeat,status,e_t_m,e_r_rad,inlier_ratio,residual_m");
  // Every row's inlier ratio is a share, and the nearest pair keeps nearly all its points.
  std::istringstream rows(text.substr(text.find('\n') + 1));
  std::string row;
  while (std::getline(rows, row)) {
    const auto last = row.rfind(','), before = row.rfind(',', last - 1);
    const double inlier = std::stod(row.substr(before + 1, last - before - 1));
    EXPECT_GT(inlier, 0.0) << row;
    EXPECT_LE(inlier, 1.0) << row;
    if (row.rfind("103,104,", 0) == 0) {
      EXPECT_GT(inlier, 0.8) << row;
    }
  }
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 1 + 4 * 3);
  EXPECT_NE(text.find("\n103,104,0.2"), std::string::npos);
  EXPECT_GT(test::read_bytes(plot).size(), 8u);
  EXPECT_EQ(test::run_tnr("prune " + dense() + " --study 5").exit_code, 2);  // no node 5
}

TEST_F(PruneCli, BadInputExitsTwoWithOneLine) {
  const auto missing = test::run_tnr("prune /nonexistent/dense.tnrmap -o " + (*dir_ / "x.tnrmap").string());
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_EQ(std::count(missing.err.begin(), missing.err.end(), '\n'), 1) << missing.err;
  const auto garbage = *dir_ / "garbage.tnrmap";
  test::write_text(garbage, "not a map at all, not even SQLite");
  const auto corrupt = test::run_tnr("prune " + garbage.string() + " -o " + (*dir_ / "y.tnrmap").string());
  EXPECT_EQ(corrupt.exit_code, 2);
  EXPECT_EQ(std::count(corrupt.err.begin(), corrupt.err.end(), '\n'), 1) << corrupt.err;
  EXPECT_EQ(test::run_tnr("prune " + dense()).exit_code, 2);                                 // no -o
  EXPECT_EQ(test::run_tnr("prune " + dense() + " -o a.tnrmap --eps-pos -1").exit_code, 2);  // out of range
  EXPECT_EQ(test::run_tnr("prune " + dense() + " -o a.tnrmap --config /nonexistent.yaml").exit_code, 2);
  EXPECT_FALSE(std::filesystem::exists(*dir_ / "x.tnrmap"));
}

}  // namespace
}  // namespace tnr
