// `tnr envelope data | train | predict | eval` (seed 001): training rows from a real simulated
// repeat that starts on the path and moves out, the model trained on them predicting the map's
// envelope (ENV.csv, PNG, corridors written into the map), a model fitted to rows whose quality
// falls with the offset judged on held-out rows, and bad input refused with the file named.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>

#include "../unit/map_store_fixtures.hpp"
#include "test_support.hpp"
#include "tnr/mapping/map_store.hpp"
#include "tnr/envelope_model.hpp"
#include "tnr/envelope_rows.hpp"
#include "tnr/text_fields.hpp"

namespace {

using tnr::test::q;
using tnr::test::run_tnr;
using tnr::test::TempDir;
using tnr::tools::EnvelopeRow;

// Two kinds of place: quality ~0.95 within 0.5 m of the path at the open place and within
// 0.8 m at the structured one, falling to ~0.3 beyond; success where quality >= 0.8.
std::vector<EnvelopeRow> synthetic_rows(std::size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> d(-1.2, 1.2);
  std::normal_distribution<double> noise(0, 0.02);
  std::vector<EnvelopeRow> rows;
  for (std::size_t i = 0; i < n; ++i) {
    EnvelopeRow r;
    const bool structured = i % 2 == 0;
    r.node = structured ? 1 : 2;
    r.t = static_cast<double>(i);
    r.offset_m = d(rng);
    r.curvature_per_m = structured ? 0.0 : 0.1;
    const double reach = structured ? 0.8 : 0.5;
    r.quality = (std::abs(r.offset_m) < reach ? 0.95 : 0.3) + noise(rng);
    r.success = r.quality >= 0.8;
    r.position_error_m = r.success ? 0.02 : -1;
    r.appearance = {structured ? std::vector<double>{0, 0.5, 0, 0.4, 0, 0.1} : std::vector<double>{0, 0.9, 0.1, 0, 0, 0},
                    std::vector<double>(32, 1.0 / 32), std::vector<double>(16, 0.25)};
    rows.push_back(r);
  }
  return rows;
}

TEST(EnvelopeCli, TrainsOnRowsWhoseQualityFallsWithTheOffsetAndPredictsHeldOutRows) {
  TempDir dir;
  std::string error;
  ASSERT_TRUE(tnr::tools::write_envelope_rows((dir / "train.csv").string(), synthetic_rows(240, 1), error)) << error;
  ASSERT_TRUE(tnr::tools::write_envelope_rows((dir / "test.csv").string(), synthetic_rows(200, 2), error)) << error;
  const auto t = run_tnr("envelope train --data " + q(dir / "train.csv") + " -o " + q(dir / "model.json") + " --json");
  ASSERT_EQ(t.exit_code, 0) << t.err;
  const auto tj = nlohmann::json::parse(t.out);
  EXPECT_EQ(tj["n"], 240);
  EXPECT_DOUBLE_EQ(tj["success_quality"].get<double>(), 0.8);  // the shipped repeat.min_inlier_ratio
  EXPECT_LT(tj["theta"]["l_d"].get<double>(), 1.0);  // the quality changes within the offsets seen
  EXPECT_TRUE(std::isfinite(tj["log_marginal_likelihood"].get<double>()));
  const auto e = run_tnr("envelope eval --model " + q(dir / "model.json") + " --data " + q(dir / "test.csv") + " --json");
  ASSERT_EQ(e.exit_code, 0) << e.err;
  const auto ej = nlohmann::json::parse(e.out);
  EXPECT_EQ(ej["n"], 200);
  EXPECT_GT(ej["f1"].get<double>(), 0.9);
  EXPECT_GT(ej["precision"].get<double>(), 0.85);
  EXPECT_GT(ej["recall"].get<double>(), 0.85);
  EXPECT_LT(ej["rmse"].get<double>(), 0.2);
  // The model file reads back as written.
  tnr::tools::EnvelopeModel m;
  ASSERT_TRUE(tnr::tools::load_envelope_model(dir / "model.json", m, error)) << error;
  EXPECT_EQ(m.data.X.rows(), 240);
  EXPECT_EQ(m.data.X.cols(), 8);  // class histogram (6) + d + c
}

TEST(EnvelopeCli, ADamagedDataFileOrModelIsRefusedWithTheFileAndPlaceNamed) {
  TempDir dir;
  std::string error;
  ASSERT_TRUE(tnr::tools::write_envelope_rows((dir / "rows.csv").string(), synthetic_rows(10, 3), error));
  std::string text = tnr::test::read_text(dir / "rows.csv");
  text.replace(text.find('\n', text.find('\n') + 1) + 1, 3, "nan");  // row 3 starts with nan
  tnr::test::write_text(dir / "bad.csv", text);
  const auto r = run_tnr("envelope train --data " + q(dir / "bad.csv") + " -o " + q(dir / "m.json"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("bad.csv:3"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "m.json"));
  tnr::test::write_text(dir / "model.json", R"({"format": "tnr-envelope-model", "descriptor": "class_histogram",
    "theta": {"l_a": 1, "l_d": -1, "l_c": 1, "sigma_f": 1, "sigma_n": 0.1}, "log_marginal_likelihood": 0,
    "success_quality": 0.8, "X": [[0, 0, 0, 0, 0, 0, 0, 0]], "y": [1]})");
  const auto e = run_tnr("envelope eval --model " + q(dir / "model.json") + " --data " + q(dir / "rows.csv"));
  EXPECT_EQ(e.exit_code, 2);
  EXPECT_NE(e.err.find("theta"), std::string::npos) << e.err;
}

TEST(EnvelopeCli, DataRowsFromASimulatedRepeatThatMovesOutToHalfAMetreTrainAModelWhoseCorridorsTheMapKeeps) {
  TempDir dir;
  const auto d = dir.path();
  const auto taught = tnr::test::simulate_and_teach(d, "hallway", 7);
  ASSERT_EQ(taught.exit_code, 0) << taught.err;
  ASSERT_EQ(run_tnr("sim --world hallway --pass repeat --offset 0.5 --offset-ramp 3 --seconds 7 --out " + q(d / "repeat")).exit_code, 0);
  run_tnr("repeat --map " + q(d / "map.tnrmap") + " --lidar " + q(d / "repeat/lidar.pcap") + " --base " +
          q(d / "repeat/base.candump") + " --out " + q(d / "traj.csv"));
  const auto r = run_tnr("envelope data --map " + q(d / "map.tnrmap") + " --traj " + q(d / "traj.csv") + " --truth " +
                         q(d / "repeat/groundtruth.csv") + " --teach-truth " + q(d / "teach/groundtruth.csv") + " -o " +
                         q(d / "data.csv") + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::vector<EnvelopeRow> rows;
  std::string error;
  ASSERT_TRUE(tnr::tools::read_envelope_rows((d / "data.csv").string(), rows, error)) << error;
  ASSERT_GT(rows.size(), 55u);  // ~10 scans a second for 7 s
  EXPECT_NEAR(rows.front().offset_m, 0.0, 0.05);  // it starts on the taught path ...
  EXPECT_NEAR(rows.back().offset_m, 0.5, 0.08);   // ... and ends half a metre left of it
  std::size_t ok = 0;
  for (const EnvelopeRow& row : rows) {
    ok += row.success;
    double share = 0;
    for (double v : row.appearance_by(tnr::loc::envelope::Descriptor::ClassHistogram)) share += v;
    EXPECT_NEAR(share, 1.0, 1e-5);  // every node's local map has points within 30 m (6 digits in the CSV)
    EXPECT_GE(row.quality, 0.0);
    EXPECT_LE(row.quality, 1.0);
  }
  EXPECT_GT(ok, rows.size() * 9 / 10);  // the hallway localises at half a metre

  // A model from those rows predicts the map's envelope: ENV.csv, the figure, the corridors
  // stored in a copy of the map and described by `tnr inspect`.
  ASSERT_EQ(run_tnr("envelope train --data " + q(d / "data.csv") + " -o " + q(d / "model.json") + " --restarts 2").exit_code, 0);
  const auto p = run_tnr("envelope predict --model " + q(d / "model.json") + " --map " + q(d / "map.tnrmap") +
                         " --offsets -1:1:0.1 -o " + q(d / "env.csv") + " --png " + q(d / "env.png") + " --measured " +
                         q(d / "data.csv") + " --write-map " + q(d / "enveloped.tnrmap") + " --json");
  ASSERT_EQ(p.exit_code, 0) << p.err;
  const auto pj = nlohmann::json::parse(p.out);
  const std::size_t nodes = pj["nodes"];
  EXPECT_EQ(pj["offsets"], 21);
  std::vector<std::string> lines;
  {
    std::ifstream in(d / "env.csv");
    for (std::string line; std::getline(in, line);) lines.push_back(line);
  }
  ASSERT_EQ(lines.size(), 1 + nodes * 21);
  EXPECT_EQ(lines[0], "node,offset_m,quality_mean,quality_sd,p_success");
  std::size_t high_on_path = 0;
  for (std::size_t i = 1; i < lines.size(); ++i) {
    const auto f = tnr::tools::text::split(lines[i], ',');
    ASSERT_EQ(f.size(), 5u) << lines[i];
    const auto num = [&](std::size_t k) { return std::stod(std::string(f[k])); };
    const double offset = num(1), mean = num(2), sd = num(3), ps = num(4);
    EXPECT_GE(sd, 0.0);
    EXPECT_GE(ps, 0.0);
    EXPECT_LE(ps, 1.0);
    if (std::abs(offset) < 1e-9) high_on_path += mean > 0.8;
  }
  EXPECT_GT(high_on_path, nodes * 9 / 10);  // where it measured ~0.98, it predicts it
  const std::string png = tnr::test::read_text(d / "env.png");
  ASSERT_GT(png.size(), 1000u);
  EXPECT_EQ(png.substr(1, 3), "PNG");
  const auto i = run_tnr("inspect " + q(d / "enveloped.tnrmap") + " --json");
  ASSERT_EQ(i.exit_code, 0) << i.err;
  const auto ij = nlohmann::json::parse(i.out);
  ASSERT_TRUE(ij.contains("corridors")) << i.out;
  EXPECT_EQ(ij["corridors"]["count"], nodes);
  EXPECT_DOUBLE_EQ(ij["corridors"]["level"].get<double>(), 0.9);
  EXPECT_EQ(ij["corridors"]["model"], "model.json");
  EXPECT_NEAR(ij["corridors"]["left_mean_m"].get<double>(), pj["corridor_left_mean_m"].get<double>(), 1e-9);
  EXPECT_GE(ij["corridors"]["left_mean_m"].get<double>(), 0.3);  // it localised out to 0.5 m left
  EXPECT_EQ(ij["nodes"], nodes);  // the nodes themselves untouched
  EXPECT_FALSE(nlohmann::json::parse(run_tnr("inspect " + q(d / "map.tnrmap") + " --json").out).contains("corridors"));

  // Without --model: the shipped one (config/envelope_model.json, trained on five simulated worlds).
  const auto shipped = run_tnr("envelope predict --map " + q(d / "map.tnrmap") + " -o " + q(d / "env2.csv") + " --json");
  ASSERT_EQ(shipped.exit_code, 0) << shipped.err;
  const auto sj = nlohmann::json::parse(shipped.out);
  EXPECT_NE(sj["model"].get<std::string>().find("envelope_model.json"), std::string::npos);
  EXPECT_EQ(sj["nodes"], nodes);
  EXPECT_EQ(sj["offsets"], 41);  // teach_repeat.yaml envelope: -1 to 1 m by 0.05
  EXPECT_GT(sj["nodes_on_path"].get<std::size_t>(), nodes * 9 / 10);  // the hallway localises on its path
}

TEST(EnvelopeCli, PruneSkipsTheLocalisesPairsAModelOfPairsIsSureOfAndRunsTheRest) {
  TempDir dir;
  const auto d = dir.path();
  ASSERT_EQ(tnr::test::simulate_and_teach(d, "hallway", 12, "dense.tnrmap").exit_code, 0);
  const std::string prune = "prune " + q(d / "dense.tnrmap") + " --samples 8 --threads 2 -q --json";
  const auto plain = run_tnr(prune + " -o " + q(d / "plain.tnrmap") + " --report " + q(d / "report.json"));
  ASSERT_EQ(plain.exit_code, 0) << plain.err;
  const auto pj = nlohmann::json::parse(plain.out);
  // PAIRS.csv: one row per pair LOCALISES ran, x = [a_k, distance k -> l, c_k], y = its outcome.
  const auto rows = run_tnr("envelope data --map " + q(d / "dense.tnrmap") + " --prune-report " + q(d / "report.json") +
                            " -o " + q(d / "pairs.csv") + " --json");
  ASSERT_EQ(rows.exit_code, 0) << rows.err;
  EXPECT_EQ(nlohmann::json::parse(rows.out)["rows"], pj["pairs_tested"]);
  std::vector<EnvelopeRow> pairs;
  std::string error;
  ASSERT_TRUE(tnr::tools::read_envelope_rows((d / "pairs.csv").string(), pairs, error)) << error;
  ASSERT_GT(pairs.size(), 20u);
  for (EnvelopeRow& r : pairs) {
    EXPECT_EQ(r.target, tnr::tools::RowTarget::Localises);
    EXPECT_GT(r.offset_m, 0.05);  // l lies ahead of k
    EXPECT_EQ(r.quality, r.success ? 1.0 : 0.0);  // y: the outcome itself
    // A rule the model can be sure of: a pair closer than 0.5 m localises, a farther one not.
    r.success = r.offset_m < 0.5;
    r.quality = r.success ? 1.0 : 0.0;
  }
  ASSERT_TRUE(tnr::tools::write_envelope_rows((d / "rule.csv").string(), pairs, error)) << error;
  const auto t = run_tnr("envelope train --data " + q(d / "rule.csv") + " -o " + q(d / "pairs_model.json") + " --restarts 2 --json");
  ASSERT_EQ(t.exit_code, 0) << t.err;
  EXPECT_DOUBLE_EQ(nlohmann::json::parse(t.out)["success_quality"].get<double>(), 0.5);  // y is 1 or 0
  const auto screened = run_tnr(prune + " -o " + q(d / "screened.tnrmap") + " --envelope " + q(d / "pairs_model.json") +
                                " --report " + q(d / "screened.json"));
  ASSERT_EQ(screened.exit_code, 0) << screened.err;
  const auto sj = nlohmann::json::parse(screened.out);
  std::printf("ICP calls %d -> %d, kept %d -> %d, %d pairs predicted\n", pj["icp_calls"].get<int>(),
              sj["icp_calls"].get<int>(), pj["nodes_after"].get<int>(), sj["nodes_after"].get<int>(),
              sj["pairs_predicted"].get<int>());
  EXPECT_GT(sj["pairs_predicted"].get<int>(), 0);
  EXPECT_LT(sj["icp_calls"].get<int>(), pj["icp_calls"].get<int>());
  // The predictions follow the rule (nodes 0.2-0.25 m apart): next neighbours pass, three apart
  // (0.6 m and more) fail; the early stop ends a reference's row at its first failure, so
  // farther pairs are seldom asked.
  std::size_t near = 0, far = 0;
  const auto report = nlohmann::json::parse(tnr::test::read_text(d / "screened.json"));
  for (const auto& p : report["pairs"]) {
    if (!p["predicted"].get<bool>()) continue;
    EXPECT_EQ(p["icp_calls"], 0);
    const int gap = p["l"].get<int>() - p["k"].get<int>();
    if (gap == 1) {
      EXPECT_TRUE(p["localises"].get<bool>());
      ++near;
    }
    if (gap >= 3) {
      EXPECT_FALSE(p["localises"].get<bool>());
      ++far;
    }
  }
  EXPECT_GT(near, 5u);
  EXPECT_GT(far, 0u);
  // Each model serves its own command only.
  const auto wrong = run_tnr("envelope predict --model " + q(d / "pairs_model.json") + " --map " + q(d / "plain.tnrmap") +
                             " -o " + q(d / "env.csv"));
  EXPECT_EQ(wrong.exit_code, 2);
  EXPECT_NE(wrong.err.find("LOCALISES pairs"), std::string::npos) << wrong.err;
  ASSERT_TRUE(tnr::tools::write_envelope_rows((d / "rows.csv").string(), synthetic_rows(40, 5), error));
  ASSERT_EQ(run_tnr("envelope train --data " + q(d / "rows.csv") + " -o " + q(d / "repeat_model.json")).exit_code, 0);
  const auto wrong2 = run_tnr(prune + " -o " + q(d / "x.tnrmap") + " --envelope " + q(d / "repeat_model.json"));
  EXPECT_EQ(wrong2.exit_code, 2);
  EXPECT_NE(wrong2.err.find("repeat scans"), std::string::npos) << wrong2.err;
  EXPECT_FALSE(std::filesystem::exists(d / "x.tnrmap"));
}

TEST(EnvelopeCli, PredictOnASmallMapGivesEachNodeTheCorridorItsModelSays) {
  // Ten nodes like a teach pass's; noisy rows of their own appearance whose quality holds to
  // 0.6 m left and 0.3 m right of the path: the corridor predicted at P >= 0.9 lies inside that.
  TempDir dir;
  const auto d = dir.path();
  const tnr::mapping::TopometricMap map = tnr::test::make_map(10, 2000);
  ASSERT_TRUE(tnr::mapping::write_map(d / "map.tnrmap", map).ok());
  std::vector<EnvelopeRow> rows;
  std::string error;
  {
    tnr::mapping::MapReader reader;
    ASSERT_TRUE(reader.open(d / "map.tnrmap").ok());
    const tnr::loc::TaughtPath route(tnr::mapping::taught_route(reader));
    for (std::size_t i = 0; i < reader.nodes().size(); ++i) {
      EnvelopeRow place;  // a and c as `envelope data` and `predict` take them from the map
      ASSERT_TRUE(tnr::tools::describe_node(reader, route, i, place, error)) << error;
      std::mt19937 rng(static_cast<unsigned>(i));
      std::uniform_real_distribution<double> offset(-1.2, 1.2);
      std::normal_distribution<double> noise(0, 0.02);
      for (int k = 0; k < 30; ++k) {
        EnvelopeRow r = place;
        r.node = reader.nodes()[i].id;
        r.offset_m = offset(rng);
        r.quality = (r.offset_m <= 0.6 && r.offset_m >= -0.3 ? 0.97 : 0.4) + noise(rng);
        r.success = r.quality >= 0.8;
        rows.push_back(r);
      }
    }
  }
  ASSERT_TRUE(tnr::tools::write_envelope_rows((d / "rows.csv").string(), rows, error)) << error;
  const auto tr = run_tnr("envelope train --data " + q(d / "rows.csv") + " -o " + q(d / "m.json") + " --restarts 2");
  ASSERT_EQ(tr.exit_code, 0) << tr.err;
  const auto p = run_tnr("envelope predict --model " + q(d / "m.json") + " --map " + q(d / "map.tnrmap") + " -o " +
                         q(d / "env.csv") + " --png " + q(d / "env.png") + " --write-map " + q(d / "map.tnrmap") + " --json");
  ASSERT_EQ(p.exit_code, 0) << p.err;
  EXPECT_EQ(nlohmann::json::parse(p.out)["nodes_on_path"], 10) << p.out;
  tnr::mapping::MapReader reader;  // --write-map onto --map itself: replaced atomically, whole
  ASSERT_TRUE(reader.open(d / "map.tnrmap").ok());
  ASSERT_EQ(reader.metadata().corridors.size(), 10u);
  for (const auto& c : reader.metadata().corridors) {
    EXPECT_GE(c.left_m, 0.4);
    EXPECT_LE(c.left_m, 0.6 + 1e-9);
    EXPECT_GE(c.right_m, 0.1);
    EXPECT_LE(c.right_m, 0.3 + 1e-9);
  }
  EXPECT_EQ(reader.nodes().size(), 10u);
  EXPECT_EQ(tnr::test::read_text(d / "env.png").substr(1, 3), "PNG");
}

TEST(EnvelopeCli, PredictRefusesABadOffsetGridAndAMissingModelWithTheReason) {
  TempDir dir;
  for (const char* bad : {"1:-1:0.1", "-1:1:0", "-1:1", "a:1:0.1", "-1:1:0.00001"}) {
    const auto r = run_tnr(std::string("envelope predict --model x.json --map x.tnrmap -o e.csv --offsets ") + bad);
    EXPECT_EQ(r.exit_code, 2) << bad;
    EXPECT_NE(r.err.find("--offsets"), std::string::npos) << bad << ": " << r.err;
  }
  const auto m = run_tnr("envelope predict --model " + q(dir / "none.json") + " --map x.tnrmap -o " + q(dir / "e.csv"));
  EXPECT_EQ(m.exit_code, 2);
  EXPECT_NE(m.err.find("none.json"), std::string::npos) << m.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "e.csv"));
}

}  // namespace
