// `tnr repeat --drive` as a user runs it, against `tnr sim --serve` in another process: Ctrl-C
// stops the robot first and then ends the run (exit 1, the stop in the JSON), what cannot be
// driven is refused with exit 2 before anything moves, and the same drive runs on the robot's
// own addresses (lidar 192.168.1.201, the A300's MCU 192.168.131.2) inside a network namespace
// the test makes, where `ip netns` works.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "test_support.hpp"

namespace {

using tnr::test::quoted_tnr_path;
using tnr::test::run_shell;
using tnr::test::run_tnr;
using tnr::test::TempDir;
using tnr::test::free_udp_port;

using tnr::test::q;


class RepeatDriveCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir();
    const std::string d = dir_->path().string();
    const auto taught = tnr::test::simulate_and_teach(d, "hallway", 8, "dense.tnrmap");
    ASSERT_EQ(taught.exit_code, 0) << taught.err;
  }
  static void TearDownTestSuite() { delete dir_; }
  static TempDir* dir_;
};
TempDir* RepeatDriveCli::dir_ = nullptr;

TEST_F(RepeatDriveCli, CtrlCStopsTheRobotFirstThenEndsTheRunWithExitOne) {
  const auto d = dir_->path();
  const auto served = d / "served";
  // The robot served on free ports; the drive interrupted (SIGINT) 5 s in, mid-route.
  const std::string tnr = quoted_tnr_path();
  const auto r = run_shell("{ " + tnr + " sim --world hallway --serve --seconds 30 --lidar-port " + std::to_string(free_udp_port()) +
                           " --base-port 0 --out " + q(served) + " & robot=$!; while [ ! -f " + q(served / "meta.json") +
                           " ] && kill -0 $robot; do sleep 0.05; done; " +
                           "lidar=$(sed -n 's/.*\"lidar_uri\": *\"\\([^\"]*\\)\".*/\\1/p' " + q(served / "meta.json") + "); " +
                           "base=$(sed -n 's/.*\"base_uri\": *\"\\([^\"]*\\)\".*/\\1/p' " + q(served / "meta.json") + "); " +
                           "timeout --preserve-status -s INT 5 " + tnr + " repeat --map " + q(d / "dense.tnrmap") +
                           " --lidar \"$lidar\" --base \"$base\" --drive --out " + q(d / "traj.csv") + " --json > " +
                           q(d / "drive.json") + "; echo $? > " + q(d / "code") + "; sleep 1; kill -INT $robot; wait $robot; }");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(std::stoi(tnr::test::read_text(d / "code")), 1);  // the route was not completed
  const auto j = nlohmann::json::parse(tnr::test::read_text(d / "drive.json"));
  EXPECT_FALSE(j["completed"].get<bool>());
  EXPECT_GT(j["distance_m"].get<double>(), 1.0);  // it was driving
  ASSERT_FALSE(j["stops"].empty()) << j.dump();
  // The operator's stop: a stop of its own, or a cause joining one already holding.
  const auto& causes = j["stops"].back()["causes"];
  EXPECT_NE(std::find(causes.begin(), causes.end(), "operator"), causes.end()) << j["stops"].dump();
  // The served robot stood still in the second after the run ended.
  std::ifstream truth(served / "groundtruth.csv");
  std::string line;
  std::getline(truth, line);
  std::vector<std::array<double, 3>> rows;
  while (std::getline(truth, line)) {
    std::istringstream s(line);
    std::array<double, 3> v{};
    char c;
    s >> v[0] >> c >> v[1] >> c >> v[2];
    rows.push_back(v);
  }
  ASSERT_GT(rows.size(), 200u);
  const auto& last = rows.back();
  const auto& before = rows[rows.size() - 50];  // 0.5 s earlier
  EXPECT_LT(std::hypot(last[1] - before[1], last[2] - before[2]), 0.01);
}

// A network namespace of the test's own, deleted when it goes: only its loopback, holding the
// robot's addresses, so nothing the test sends can reach any other host.
class RobotNetns {
 public:
  RobotNetns() : name_("tnr-test-" + std::to_string(::getpid())) {
    const auto r = run_shell("ip netns add " + name_ + " 2>&1");
    if (r.exit_code != 0) {
      why_ = "ip netns add failed (needs root and iproute2): " + r.out;
      return;
    }
    made_ = true;
    // The sensor and the robot PC's lidar-side address; the MCU and the PC's side of its link.
    std::string cmd = "ip -n " + name_ + " link set lo up";
    for (const char* a : {"192.168.1.201", "192.168.1.100", "192.168.131.2", "192.168.131.1"})
      cmd += std::string(" && ip -n ") + name_ + " addr add " + a + "/32 dev lo";
    const auto up = run_shell(cmd + " 2>&1");
    if (up.exit_code != 0) why_ = "cannot give the namespace the robot's addresses: " + up.out;
  }
  ~RobotNetns() {
    if (made_) run_shell("ip netns del " + name_);
  }
  bool usable() const { return made_ && why_.empty(); }
  const std::string& why() const { return why_; }
  std::string exec() const { return "ip netns exec " + name_ + " "; }

 private:
  std::string name_, why_;
  bool made_ = false;
};

TEST_F(RepeatDriveCli, TheSameDriveRunsOnTheRobotsOwnAddressesInsideANetworkNamespace) {
  const RobotNetns ns;
  if (!ns.usable()) GTEST_SKIP() << ns.why();
  const auto d = dir_->path();
  const auto served = d / "served_netns";
  const std::string tnr = quoted_tnr_path();
  // The robot's default ports too: the namespace is the test's alone.
  const auto r = run_shell(
      "{ " + ns.exec() + tnr + " sim --world hallway --serve --seconds 60 --lidar-address 192.168.1.201 " +
      "--lidar-dest 192.168.1.100 --base-address 192.168.131.2 --out " + q(served) + " & robot=$!; while [ ! -f " +
      q(served / "meta.json") + " ] && kill -0 $robot; do sleep 0.05; done; timeout --preserve-status -s INT 50 " +
      ns.exec() + tnr + " repeat --map " + q(d / "dense.tnrmap") +
      " --lidar udp://192.168.1.201:2368 --base slcan+udp://192.168.131.2:11412 --drive --out " + q(d / "traj_netns.csv") +
      " --json > " + q(d / "drive_netns.json") + "; echo $? > " + q(d / "code_netns") + "; kill -INT $robot; wait $robot; }");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto meta = nlohmann::json::parse(tnr::test::read_text(served / "meta.json"));
  EXPECT_EQ(meta["lidar_uri"].get<std::string>().rfind("udp://192.168.1.201:2368", 0), 0u) << meta.dump();
  EXPECT_EQ(meta["base_uri"].get<std::string>(), "slcan+udp://192.168.131.2:11412");
  EXPECT_EQ(std::stoi(tnr::test::read_text(d / "code_netns")), 0) << tnr::test::read_text(d / "drive_netns.json");
  const auto j = nlohmann::json::parse(tnr::test::read_text(d / "drive_netns.json"));
  EXPECT_TRUE(j["completed"].get<bool>());
  EXPECT_GT(j["distance_m"].get<double>(), 3.0);
  EXPECT_EQ(j["allocations_after_start"].get<int>(), 0);
}

TEST_F(RepeatDriveCli, WhatCannotBeDrivenIsRefusedWithExitTwo) {
  const auto d = dir_->path();
  const std::string map = " --map " + q(d / "dense.tnrmap") + " --out " + q(d / "x.csv");
  // A recording cannot be driven.
  auto r = run_tnr("repeat" + map + " --lidar " + q(d / "teach/lidar.pcap") + " --base " + q(d / "teach/base.candump") + " --drive");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("live sources"), std::string::npos) << r.err;
  // Drive flags without --drive.
  r = run_tnr("repeat" + map + " --lidar " + q(d / "teach/lidar.pcap") + " --base " + q(d / "teach/base.candump") + " --offset 0.5");
  EXPECT_EQ(r.exit_code, 2);
  // An offset beyond the off-path stop would stop the robot at once.
  r = run_tnr("repeat" + map + " --lidar udp://127.0.0.1:" + std::to_string(free_udp_port()) +
              " --base slcan+udp://127.0.0.1:1 --drive --offset 0.8");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("off-path"), std::string::npos) << r.err;
  // Laps round a route that does not come back to its start.
  r = run_tnr("repeat" + map + " --lidar udp://127.0.0.1:" + std::to_string(free_udp_port()) +
              " --base slcan+udp://127.0.0.1:1 --drive --laps 3");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("closed route"), std::string::npos) << r.err;
}

}  // namespace
