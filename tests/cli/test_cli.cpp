// The `tnr` CLI as a user runs it: help, exit codes, one-line errors, and `tnr decode`
// on the real captures, including bad and truncated input.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "test_support.hpp"

using tnr::test::run_tnr;
using tnr::test::TempDir;

namespace {
// Shell-quoted. Built by appending: GCC 12 warns falsely (-Wrestrict) on "lit" + std::string.
using tnr::test::q;
int count_lines(const std::string& s) { return static_cast<int>(std::count(s.begin(), s.end(), '\n')); }
}  // namespace

TEST(Cli, HelpListsTheCommandsAndExitsZero) {
  const auto r = run_tnr("--help");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("decode"), std::string::npos);
  EXPECT_NE(r.out.find("record"), std::string::npos);
  EXPECT_NE(r.out.find("demo"), std::string::npos);
  const auto d = run_tnr("decode --help");
  EXPECT_EQ(d.exit_code, 0);
  EXPECT_NE(d.out.find("--min-range"), std::string::npos);
  EXPECT_NE(d.out.find("--format"), std::string::npos);
}

TEST(Cli, UsageErrorsExitTwoWithOneLineOnStderr) {
  for (const char* args : {"", "frobnicate", "decode", "decode x.pcap --out /tmp/x --format las",
                           "decode x.pcap --out /tmp/x --min-range -3"}) {
    const auto r = run_tnr(args);
    EXPECT_EQ(r.exit_code, 2) << args;
    EXPECT_EQ(count_lines(r.err), 1) << args << ": " << r.err;
  }
}

TEST(Cli, DecodeWritesOneCsvPerScanAndReportsJson) {
  TempDir out;
  const auto r = run_tnr("decode " + q(tnr::test::monterey_pcap()) + " --out " + q(out.path()) + " --min-range 0 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  for (const char* key : {"frames", "data_packets", "position_packets", "dropped", "ignored", "scans",
                          "complete_scans", "points", "truncated"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_EQ(j["frames"], 3001);
  EXPECT_EQ(j["data_packets"], 2702);
  EXPECT_EQ(j["position_packets"], 299);
  EXPECT_EQ(j["dropped"], 0);
  EXPECT_EQ(j["ignored"], 0);
  EXPECT_EQ(j["scans"], 19);
  EXPECT_EQ(j["complete_scans"], 17);
  EXPECT_EQ(j["points"], 872800);
  EXPECT_EQ(j["truncated"], false);

  // One file per scan, in scan order, partial first and last included; rows in firing order.
  for (int k = 0; k < 19; ++k) {
    char name[32];
    std::snprintf(name, sizeof name, "scan_%06d.csv", k);
    ASSERT_TRUE(std::filesystem::exists(out / name)) << name;
  }
  EXPECT_FALSE(std::filesystem::exists(out / "scan_000019.csv"));
  const std::string last = tnr::test::read_text(out / "scan_000018.csv");
  EXPECT_EQ(last.substr(0, last.find('\n')), "x,y,z,intensity,laser,ring,azimuth_deg,distance,time_s,return");
  EXPECT_EQ(count_lines(last), 396 + 1);
  const std::string first = tnr::test::read_text(out / "scan_000000.csv");
  EXPECT_EQ(count_lines(first), 27649 + 1);
}

TEST(Cli, DefaultMinimumRangeDropsNearReturns) {
  TempDir a, b;
  const auto all = run_tnr("decode " + q(tnr::test::monterey_pcap()) + " --out " + q(a.path()) + " --min-range 0 --json");
  // The capture has no return under the default 0.4 m; 2 m drops the ground near the car.
  const auto near = run_tnr("decode " + q(tnr::test::monterey_pcap()) + " --out " + q(b.path()) + " --min-range 2 --json");
  ASSERT_EQ(all.exit_code, 0);
  ASSERT_EQ(near.exit_code, 0);
  const auto ja = nlohmann::json::parse(all.out), jb = nlohmann::json::parse(near.out);
  EXPECT_LT(jb["points"].get<long>(), ja["points"].get<long>());
  EXPECT_EQ(ja["points"].get<long>() - jb["points"].get<long>(), jb["out_of_range"].get<long>());
}

TEST(Cli, DecodeWritesPly) {
  TempDir out;
  const auto r = run_tnr("decode " + q(tnr::test::data_path("foxglove-velodyne-cloud/HDL32E_PACKET1.derived.pcap")) +
                         " --out " + q(out.path()) + " --format ply --min-range 0 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto bytes = tnr::test::read_bytes(out / "scan_000000.ply");
  const std::string text(bytes.begin(), bytes.end());
  const auto end = text.find("end_header\n");
  ASSERT_NE(end, std::string::npos);
  EXPECT_NE(text.find("format binary_little_endian 1.0"), std::string::npos);
  EXPECT_NE(text.find("element vertex 382"), std::string::npos);
  // x y z azimuth distance (float) + intensity laser ring return (uchar) + time (double) = 32 B.
  EXPECT_EQ(bytes.size() - (end + 11), 382u * 32u);
  float x = 0;
  std::memcpy(&x, bytes.data() + end + 11, 4);
  EXPECT_NEAR(x, -1.5504857, 1e-5);
}

TEST(Cli, ATruncatedCaptureEndsCleanlyAndIsFlagged) {
  TempDir dir;
  auto bytes = tnr::test::read_bytes(tnr::test::monterey_pcap());
  bytes.resize(bytes.size() / 2 + 123);  // cut mid-record
  tnr::test::write_bytes(dir / "cut.pcap", bytes);
  const auto r = run_tnr("decode " + q(dir / "cut.pcap") + " --out " + q(dir / "out") + " --json");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["truncated"], true);
  EXPECT_GT(j["data_packets"].get<int>(), 1000);
  EXPECT_NE(r.err.find("warning"), std::string::npos);
  EXPECT_EQ(count_lines(r.err), 1);
}

TEST(Cli, NotAPcapIsRefusedWithTheReason) {
  TempDir dir;
  tnr::test::write_text(dir / "notes.pcap", "these are not packets\n");
  const auto r = run_tnr("decode " + q(dir / "notes.pcap") + " --out " + q(dir / "out"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(count_lines(r.err), 1);
  EXPECT_NE(r.err.find("notes.pcap"), std::string::npos) << r.err;
  const auto missing = run_tnr("decode " + q(dir / "absent.pcap") + " --out " + q(dir / "out"));
  EXPECT_EQ(missing.exit_code, 2);
}

TEST(Cli, ANonFiniteNumberOrANegativeCountOnAnyFlagIsRefusedNamingTheFlagBeforeAnythingIsWritten) {
  // NaN compares false, so it passed every range check: `sim --offset nan` filled the disk.
  TempDir dir;
  const std::string out = q(dir / "out");
  const char* cases[][2] = {
      {"sim --world hallway --pass repeat --offset nan --out ", "--offset"},
      {"sim --world hallway --pass repeat --offset-ramp inf --out ", "--offset-ramp"},
      {"sim --world hallway --pass teach --seconds -inf --out ", "--seconds"},
      {"prune x.tnrmap --x NaN -o ", "--x"},
      {"envelope predict --model m.json --map x.tnrmap --level nan -o ", "envelope predict: --level"},
      {"loopclose x.tnrmap --huber inf -o ", "--huber"},
      {"elevation --cloud x.csv --origin 0,nan,0 --out ", "--origin"},
  };
  for (const auto& c : cases) {
    const auto r = run_tnr(std::string(c[0]) + out);
    EXPECT_EQ(r.exit_code, 2) << c[0];
    EXPECT_NE(r.err.find(c[1]), std::string::npos) << c[0] << ": " << r.err;
    // Either the finite check or, for a flag whose range is bounded, the range check names it.
    EXPECT_TRUE(r.err.find("finite") != std::string::npos || r.err.find("not in range") != std::string::npos)
        << c[0] << ": " << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir / "out")) << c[0];
  }
  // A count given as negative is refused, not wrapped to 2^64 - 1.
  for (const char* neg : {"prune x.tnrmap --max-reach -1 -o ", "prune x.tnrmap --cache -2 -o "}) {
    const auto r = run_tnr(std::string(neg) + out);
    EXPECT_EQ(r.exit_code, 2) << neg;
    EXPECT_NE(r.err.find("not negative"), std::string::npos) << neg << ": " << r.err;
  }
  // Finite values still pass the same check (and fail later for their own reason, here none).
  EXPECT_EQ(run_tnr("sim --world hallway --pass teach --seconds 0.5 --out " + out).exit_code, 0);
}

TEST(Cli, ARangeErrorPrintsItsLimitsReadably) {
  // CLI11 printed DBL_MAX as 309 digits ("not in range 0.000000 to 1797...").
  const auto open = run_tnr("prune x.tnrmap --y -1 -o x.tnrmap");
  EXPECT_EQ(open.exit_code, 2);
  EXPECT_NE(open.err.find("--y: Value -1 not in range: at least 0"), std::string::npos) << open.err;
  EXPECT_LT(open.err.size(), 100u) << open.err;
  const auto closed = run_tnr("sim --world hallway --rpm 5 --out x");
  EXPECT_NE(closed.err.find("--rpm: Value 5 not in range 300 to 1200"), std::string::npos) << closed.err;
}

TEST(Cli, AnOutputThatCannotBeWrittenIsRefusedBeforeAnyWork) {
  // Named before the input is even read (here it does not exist): a prune or a training of
  // minutes no longer fails at its end.
  TempDir dir;
  const std::string missing = (dir / "no" / "such").string();
  const char* cases[][3] = {
      {"prune x.tnrmap -o ", "/out.tnrmap", "no folder"},
      {"loopclose x.tnrmap -o ", "/closed.tnrmap", "no folder"},
      {"envelope train --data x.csv -o ", "/m.json", "no folder"},
      {"envelope data --map x.tnrmap --prune-report r.json -o ", "/pairs.csv", "no folder"},
  };
  for (const auto& c : cases) {
    const auto r = run_tnr(std::string(c[0]) + q(missing + c[1]));
    EXPECT_EQ(r.exit_code, 2) << c[0];
    EXPECT_NE(r.err.find(c[2]), std::string::npos) << c[0] << ": " << r.err;
    EXPECT_NE(r.err.find(c[1] + 1), std::string::npos) << c[0] << ": " << r.err;  // the file named
  }
  const auto folder = run_tnr("prune x.tnrmap -o " + q(dir.path()));
  EXPECT_EQ(folder.exit_code, 2);
  EXPECT_NE(folder.err.find("is a folder"), std::string::npos) << folder.err;
  const auto png = run_tnr("envelope predict --model m.json --map x.tnrmap -o " + q(dir / "env.csv") + " --png " + q(missing + "/e.png"));
  EXPECT_EQ(png.exit_code, 2);
  EXPECT_NE(png.err.find("e.png"), std::string::npos) << png.err;
  // No probe file is left behind.
  std::size_t files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir.path())) ++files, (void)e;
  EXPECT_EQ(files, 0u);
}

TEST(Cli, ABadConfigNamesTheFileAndKey) {
  TempDir dir;
  tnr::test::write_text(dir / "bad.yaml", "decoder:\n  return_mode: triple\n");
  const auto r = run_tnr("decode " + q(tnr::test::monterey_pcap()) + " --out " + q(dir / "out") + " --config " +
                         q(dir / "bad.yaml"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("bad.yaml: decoder.return_mode: expected one of"), std::string::npos) << r.err;
  EXPECT_EQ(count_lines(r.err), 1);
}

TEST(Cli, DemoTeachesPrunesAndRepeatsASimulatedRoute) {
  TempDir out;
  const auto r = run_tnr("demo --json --out " + q(out.path()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  // The simulated passes: the hallway's 22 m, taught, then repeated 0.5 m to the left.
  EXPECT_NEAR(j["simulate"]["teach"]["distance_m"].get<double>(), 22.0, 0.5);
  EXPECT_DOUBLE_EQ(j["simulate"]["repeat"]["offset"].get<double>(), 0.5);
  // Teach: a dense map, every scan decoded, a node every ~0.2 m along the route.
  EXPECT_EQ(j["teach"]["lidar"]["dropped"], 0);
  EXPECT_GT(j["teach"]["nodes"].get<int>(), 60);
  EXPECT_NEAR(j["teach"]["route_length_m"].get<double>(), j["simulate"]["teach"]["distance_m"].get<double>(), 1.5);
  // Prune: a subset, first and last kept.
  const auto& p = j["prune"];
  EXPECT_LE(p["nodes_after"].get<int>(), p["nodes_before"].get<int>());
  ASSERT_GE(p["kept_ids"].size(), 2u);
  EXPECT_EQ(p["kept_ids"].front(), 0);
  EXPECT_EQ(p["kept_ids"].back().get<int>(), p["nodes_before"].get<int>() - 1);
  // Repeat on the pruned map, judged against the truth.
  EXPECT_GE(j["repeat"]["localised_fraction"].get<double>(), 0.98);
  EXPECT_NEAR(j["eval"]["true_cross_track_mean_m"].get<double>(), 0.5, 0.1);
  EXPECT_LT(j["eval"]["cross_track_error_mean_m"].get<double>(), 0.05);
  EXPECT_EQ(j["eval"]["wrong"].get<int>(), 0);
  // The closed loop: the served hallway driven by `tnr repeat --drive` 0.5 m to the left.
  EXPECT_TRUE(j["drive"]["completed"].get<bool>()) << j["drive"].dump();
  EXPECT_TRUE(j["drive"]["stops"].empty()) << j["drive"]["stops"].dump();
  EXPECT_NEAR(j["drive_eval"]["true_cross_track_mean_m"].get<double>(), 0.5, 0.1);  // the start on the path included
  EXPECT_EQ(j["drive_eval"]["wrong"].get<int>(), 0);
  for (const char* f : {"dense.tnrmap", "pruned.tnrmap", "traj.csv", "prune.png", "elevation.png", "teach/lidar.pcap", "repeat/base.candump",
                        "drive_traj.csv", "served/groundtruth.csv"})
    EXPECT_TRUE(std::filesystem::exists(out / f)) << f;
}

TEST(Cli, DemoDecodesARealCaptureAndSummarisesEachScan) {
  const auto r = run_tnr("demo --json --capture " + q(tnr::test::monterey_pcap()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["scans"], 19);
  ASSERT_EQ(j["per_scan"].size(), 19u);
  EXPECT_EQ(j["per_scan"][1]["complete"], true);
  const auto text = run_tnr("demo --capture " + q(tnr::test::monterey_pcap()));
  EXPECT_EQ(text.exit_code, 0);
  EXPECT_NE(text.out.find("19 scans (17 complete)"), std::string::npos) << text.out;
}
