// `tnr sim --serve` end to end: meta.json (with the URIs) as soon as it serves, ground truth
// flushed as it runs, a capture `tnr decode` reads, the totals at the end, Ctrl-C, and every
// bad flag refused with exit 2.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <fstream>
#include <regex>
#include <string>

#include <nlohmann/json.hpp>

#include "test_support.hpp"

using tnr::test::quoted_tnr_path;
using tnr::test::run_shell;
using tnr::test::run_tnr;
using tnr::test::TempDir;
using tnr::test::free_udp_port;

namespace {

using tnr::test::q;

std::size_t lines_in(const std::filesystem::path& file) {
  std::ifstream in(file);
  std::size_t n = 0;
  for (std::string line; std::getline(in, line);) ++n;
  return n;
}


nlohmann::json read_json(const std::filesystem::path& file) {
  return nlohmann::json::parse(tnr::test::read_text(file));
}

}  // namespace

TEST(TnrSimServe, WritesMetaAtOnceTruthAsItRunsAndACaptureThatDecodes) {
  TempDir dir;
  const std::filesystem::path out = dir / "serve";
  const std::uint16_t port = free_udp_port();
  // The defaults are the robot's own ports; the test takes free ones, as runs may overlap.
  const auto help = run_tnr("sim --help");
  EXPECT_NE(help.out.find("--lidar-port INT:INT in [1 - 65534]=2368"), std::string::npos) << help.out;
  EXPECT_NE(help.out.find("--base-port INT:INT in [0 - 65535]=11412"), std::string::npos) << help.out;
  // Copies taken while it runs: meta.json as soon as it is there, the ground truth 1.3 s later
  // (flushed at 1 s). (Braces: run_shell's redirections then take the background command's
  // output too.)
  const auto r = run_shell("{ " + quoted_tnr_path() + " sim --world hallway --serve --seconds 2 --lidar-port " +
                           std::to_string(port) + " --base-port 0 --out " + q(out) + " & pid=$!; while [ ! -f " +
                           q(out / "meta.json") + " ] && kill -0 $pid; do sleep 0.02; done; cp " + q(out / "meta.json") + " " +
                           q(dir / "early.json") + "; sleep 1.3; cp " + q(out / "groundtruth.csv") + " " +
                           q(dir / "early.csv") + "; wait $pid; }");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto early = read_json(dir / "early.json");
  EXPECT_EQ(early["lidar_uri"], "udp://127.0.0.1:" + std::to_string(port) + "?position_port=" + std::to_string(port + 1));
  EXPECT_TRUE(std::regex_match(early["base_uri"].get<std::string>(), std::regex(R"(slcan\+udp://127\.0\.0\.1:[1-9][0-9]*)")))
      << early["base_uri"];
  EXPECT_EQ(early["world"], "hallway");
  EXPECT_EQ(early["seed"], 1);
  EXPECT_TRUE(early["serving"].get<bool>());
  EXPECT_GT(early["start_time"].get<double>(), 1.7e9);
  EXPECT_FALSE(early.contains("packets"));
  EXPECT_GT(lines_in(dir / "early.csv"), 50u);  // flushed within the second

  const auto meta = read_json(out / "meta.json");
  EXPECT_FALSE(meta["serving"].get<bool>());
  EXPECT_NEAR(meta["seconds"].get<double>(), 2.0, 0.01);
  EXPECT_EQ(meta["distance_m"], 0.0);  // nobody drove it
  EXPECT_EQ(meta["start_time"], early["start_time"]);
  EXPECT_NEAR(meta["packets"].get<double>(), 2.0 * 1808.4, 10.0);
  EXPECT_EQ(meta["frames"], 0);  // no robot side: nothing on the bus
  EXPECT_EQ(lines_in(out / "groundtruth.csv"), 1u + 201u);  // header, 100 Hz over [0, 2] s
  EXPECT_NE(r.out.find("served 2.0 s of hallway"), std::string::npos) << r.out;

  const auto d = run_tnr("decode " + q(out / "lidar.pcap") + " --out " + q(dir / "scans") + " --json");
  ASSERT_EQ(d.exit_code, 0) << d.err;
  const auto j = nlohmann::json::parse(d.out);
  EXPECT_EQ(j["data_packets"], meta["packets"]);
  EXPECT_EQ(j["position_packets"], meta["position_packets"]);
  EXPECT_EQ(j["dropped"], 0);
  EXPECT_EQ(j["lost_packets"], 0);
  EXPECT_NEAR(j["scans"].get<double>(), 20.0, 2.0);
}

TEST(TnrSimServe, CtrlCStopsItCleanlyWithTheTotals) {
  TempDir dir;
  const std::uint16_t port = free_udp_port();
  // A background command of a script ignores SIGINT; tnr blocks it before it serves (before
  // meta.json) and takes it all the same. --seconds 30: a safety net, should that fail.
  const auto r = run_shell("{ " + quoted_tnr_path() + " sim --world hallway --serve --seconds 30 --base-port 0" +
                           " --lidar-port " + std::to_string(port) +
                           " --lidar-dropout 0.2:0.3 --obstacle-at 2 --base-fault 0.1:101 --out " + q(dir.path()) +
                           " --json & pid=$!; while [ ! -f " + q(dir / "meta.json") + " ] && kill -0 $pid; do sleep 0.02;" +
                           " done; sleep 1; kill -INT $pid; wait $pid; }");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto meta = read_json(dir / "meta.json");
  EXPECT_FALSE(meta["serving"].get<bool>());
  EXPECT_GT(meta["seconds"].get<double>(), 0.5);
  EXPECT_LT(meta["seconds"].get<double>(), 10.0);
  EXPECT_EQ(meta["lidar_uri"], "udp://127.0.0.1:" + std::to_string(port) + "?position_port=" + std::to_string(port + 1));
  EXPECT_GT(meta["packets_withheld"].get<int>(), 500);
  EXPECT_EQ(meta["obstacle"]["along_m"], 2.0);
  EXPECT_EQ(meta["obstacle"]["size_z"], 1.0);
  EXPECT_EQ(meta["base_fault"]["wheel"], 0);
  EXPECT_EQ(meta["base_fault"]["node"], 101);
  EXPECT_EQ(nlohmann::json::parse(r.out)["packets"], meta["packets"]);  // --json: the final meta.json
}

TEST(TnrSimServe, RefusesBadValuesWithExitTwo) {
  TempDir dir;
  const std::string base = "sim --world hallway --serve --seconds 1 --base-port 0 --out " + q(dir / "x");
  for (const char* flags :
       {"--lidar-dropout nan:1", "--lidar-dropout 5", "--lidar-dropout 1:-2", "--lidar-dropout 1:0",
        "--obstacle-at -1", "--obstacle-at nan", "--obstacle-at 1000", "--obstacle-clear-after 2",
        "--obstacle-at 2 --obstacle-clear-after -1", "--base-fault 1:7", "--base-fault x:101", "--base-fault 1",
        "--start-offset nan", "--start-offset 1m", "--pass repeat", "--offset 0.5", "--seconds nan",
        "--lidar-port 0"}) {
    SCOPED_TRACE(flags);
    const auto r = run_tnr(base + " " + std::string(flags));
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  }
  // NaN slips through CLI11's range checks; refused for a simulated pass too.
  EXPECT_EQ(run_tnr("sim --world hallway --seconds nan --out " + q(dir / "z")).exit_code, 2);
  // The serve's flags mean nothing to a simulated pass.
  const auto r = run_tnr("sim --world hallway --pass teach --lidar-dropout 1:2 --out " + q(dir / "y"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--lidar-dropout is for --serve"), std::string::npos) << r.err;
}
