// `tnr status` against a running `tnr repeat` (a recorded pass replayed at its own pace) over
// its status socket: the states and nodes it goes through are seen from outside, the socket is
// mode 0660 while it runs and gone after; with nothing running, exit 3 and why.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <chrono>
#include <set>
#include <thread>

#include <nlohmann/json.hpp>

#include "test_support.hpp"

namespace {

using tnr::test::quoted_tnr_path;
using tnr::test::run_shell;
using tnr::test::run_tnr;
using tnr::test::TempDir;

using tnr::test::q;

TEST(StatusCli, AReplayedRepeatIsSeenThroughItsStatesAndNodesAndItsSocketGoesWithIt) {
  TempDir dir;
  const auto d = dir.path();
  const auto taught = tnr::test::simulate_and_teach(d, "hallway", 6);
  ASSERT_EQ(taught.exit_code, 0) << taught.err;
  const auto socket = d / "tnr.sock";
  // The repeat in the background, at the recording's pace (~6 s).
  const auto started = run_shell("{ TNR_STATUS_SOCKET=" + q(socket) + " " + quoted_tnr_path() + " repeat --map " +
                                 q(d / "map.tnrmap") + " --lidar " + q(d / "teach/lidar.pcap") + " --base " +
                                 q(d / "teach/base.candump") + " --speed 1 --out " + q(d / "traj.csv") +
                                 " >/dev/null 2>&1 & echo $! > " + q(d / "pid") + "; }");
  ASSERT_EQ(started.exit_code, 0);
  std::set<std::string> states;
  std::set<int> nodes;
  bool mode_checked = false;
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(40);
  while (std::chrono::steady_clock::now() < give_up) {
    const auto r = run_tnr("status --json --socket " + q(socket));
    if (r.exit_code == 0) {
      const auto j = nlohmann::json::parse(r.out);
      states.insert(j["state"].get<std::string>());
      nodes.insert(j["node_index"].get<int>());
      if (!mode_checked) {
        struct stat st{};
        ASSERT_EQ(::stat(socket.c_str(), &st), 0);
        EXPECT_EQ(st.st_mode & 0777, 0660u);
        mode_checked = true;
      }
    } else if (!states.empty()) {
      break;  // it has ended
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  EXPECT_TRUE(mode_checked);
  EXPECT_TRUE(states.count("repeating")) << states.size();
  EXPECT_GE(nodes.size(), 3u);  // the node switches, seen from outside
  ASSERT_FALSE(tnr::test::read_text(d / "pid").empty());
  run_shell("while kill -0 $(cat " + q(d / "pid") + ") 2>/dev/null; do sleep 0.1; done");
  EXPECT_FALSE(std::filesystem::exists(socket));
  const auto after = run_tnr("status --socket " + q(socket));
  EXPECT_EQ(after.exit_code, 3);
  EXPECT_NE(after.err.find("no tnr is running"), std::string::npos) << after.err;
}

TEST(StatusCli, ThePeopleReadableFormNamesTheStateAndTheNode) {
  TempDir dir;
  const auto d = dir.path();
  ASSERT_EQ(run_tnr("sim --world hallway --pass teach --seconds 4 --out " + q(d / "teach")).exit_code, 0);
  const auto socket = d / "tnr.sock";
  // A live-paced teach of the recording: `teaching`, with its node count.
  ASSERT_EQ(run_shell("{ TNR_STATUS_SOCKET=" + q(socket) + " " + quoted_tnr_path() + " teach --lidar " +
                      q(d / "teach/lidar.pcap") + " --base " + q(d / "teach/base.candump") + " --speed 1 --out " +
                      q(d / "map.tnrmap") + " >/dev/null 2>&1 & echo $! > " + q(d / "pid") + "; }").exit_code, 0);
  std::string seen;
  for (int i = 0; i < 100 && seen.find("teaching") == std::string::npos; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    seen = run_tnr("status --socket " + q(socket)).out;
  }
  EXPECT_NE(seen.find("teaching"), std::string::npos) << seen;
  EXPECT_NE(seen.find("nodes (last id"), std::string::npos) << seen;  // what a teach has: nodes made so far
  run_shell("while kill -0 $(cat " + q(d / "pid") + ") 2>/dev/null; do sleep 0.1; done");
  EXPECT_TRUE(std::filesystem::exists(d / "map.tnrmap"));  // the teach went on to its end
}

}  // namespace
