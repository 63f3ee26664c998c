// `tnr envelope data | train | eval` (seed 001): training rows from a real simulated repeat
// that starts on the path and moves out, a model fitted to rows whose quality falls with the
// offset and judged on held-out rows, and bad input refused with the file named.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>

#include "test_support.hpp"
#include "tnr/envelope_model.hpp"
#include "tnr/envelope_rows.hpp"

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

TEST(EnvelopeCli, DataRowsFromASimulatedRepeatThatMovesOutToHalfAMetre) {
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
}

}  // namespace
