// `tnr odom` on generated base logs against the closed form (straight line, turn in place,
// arc), its fault and bad-input reports, and `tnr base status/drive` against the in-process
// firmware model (sim://).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <functional>
#include <numeric>
#include <vector>

#include <nlohmann/json.hpp>

#include "test_support.hpp"

using tnr::test::run_tnr;
using tnr::test::TempDir;

namespace {

constexpr double kRadius = 0.1625, kTrack = 0.562 * 1.75;  // the A300 config's geometry
constexpr int kNodes[4] = {101, 102, 103, 104};
constexpr int kDirections[4] = {1, 1, -1, -1};

std::string hex_float(float v) {
  unsigned char b[4];
  std::memcpy(b, &v, 4);  // x86-64 / aarch64 are little-endian, as the Lynx payload
  char s[9];
  std::snprintf(s, sizeof s, "%02X%02X%02X%02X", b[0], b[1], b[2], b[3]);
  return s;
}

// A candump -l log of Lynx travel feedback at 50 Hz for `seconds`, the sides turning at
// (left, right) rad/s. `silent(t, node)` drops a node's frames.
std::string lynx_log(double left, double right, double seconds,
                     const std::function<bool(double, int)>& silent = [](double, int) { return false; }) {
  std::string log;
  const double t0 = 1700000000.0;
  for (int k = 0; k * 0.02 <= seconds + 1e-9; ++k) {
    const double t = k * 0.02;
    for (int i = 0; i < 4; ++i) {
      if (silent(t, i)) continue;
      const double travel = (i < 2 ? left : right) * t * kDirections[i];
      const long us = std::lround((t0 + t) * 1e6);
      char line[96];
      std::snprintf(line, sizeof line, "(%010ld.%06ld) can0 %08X#03%s\n", us / 1000000, us % 1000000,
                    (0x7000u << 7) | kNodes[i], hex_float(static_cast<float>(travel)).c_str());
      log += line;
    }
  }
  return log;
}

nlohmann::json odom(const std::string& log, const std::string& extra = "") {
  TempDir dir;
  tnr::test::write_text(dir / "base.log", log);
  const auto r = run_tnr("odom candump://'" + (dir / "base.log").string() + "' --json " + extra);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return r.exit_code == 0 ? nlohmann::json::parse(r.out) : nlohmann::json{};
}

}  // namespace

TEST(TnrOdom, StraightLine) {
  const auto j = odom(lynx_log(4.0, 4.0, 3.0));
  EXPECT_NEAR(j["final"]["x"].get<double>(), 4.0 * 3.0 * kRadius, 1e-4);
  EXPECT_NEAR(j["final"]["y"].get<double>(), 0.0, 1e-6);
  EXPECT_NEAR(j["final"]["yaw"].get<double>(), 0.0, 1e-6);
  EXPECT_EQ(j["updates"], 150);
  EXPECT_TRUE(j["faults"].empty());
}

TEST(TnrOdom, TurnInPlace) {
  const auto j = odom(lynx_log(-2.0, 2.0, 2.0));
  const double yaw = 2 * 2.0 * 2.0 * kRadius / kTrack;  // (ds_r - ds_l) / B
  EXPECT_NEAR(j["final"]["x"].get<double>(), 0.0, 1e-5);
  EXPECT_NEAR(j["final"]["y"].get<double>(), 0.0, 1e-5);
  EXPECT_NEAR(j["final"]["yaw"].get<double>(), std::remainder(yaw, 2 * M_PI), 1e-4);
}

TEST(TnrOdom, ArcMatchesTheCircle) {
  const double left = 3.0, right = 5.0, seconds = 2.0;
  const auto j = odom(lynx_log(left, right, seconds));
  const double dl = left * seconds * kRadius, dr = right * seconds * kRadius;
  const double theta = (dr - dl) / kTrack, radius = 0.5 * (dl + dr) / theta;
  EXPECT_NEAR(j["final"]["x"].get<double>(), radius * std::sin(theta), 1e-4);
  EXPECT_NEAR(j["final"]["y"].get<double>(), radius * (1 - std::cos(theta)), 1e-4);
  EXPECT_NEAR(j["final"]["yaw"].get<double>(), theta, 1e-4);
}

TEST(TnrOdom, GeometryFlagsOverrideTheConfig) {
  const auto j = odom(lynx_log(4.0, 4.0, 1.0), "--wheel-radius 0.2 --track 0.6 --track-multiplier 1");
  EXPECT_NEAR(j["final"]["x"].get<double>(), 4.0 * 0.2, 1e-4);
  const auto t = odom(lynx_log(-1.0, 1.0, 1.0), "--wheel-radius 0.2 --track 0.6 --track-multiplier 1");
  EXPECT_NEAR(t["final"]["yaw"].get<double>(), 2 * 1.0 * 0.2 / 0.6, 1e-4);
}

TEST(TnrOdom, ASilentNodeIsReportedAsAFault) {
  const auto j = odom(lynx_log(4.0, 4.0, 2.0, [](double t, int node) { return node == 2 && t > 1.0 && t < 1.3; }));
  ASSERT_EQ(j["faults"].size(), 1u);
  EXPECT_EQ(j["faults"][0], "feedback_lost");
}

TEST(TnrOdom, BadLinesAndFramesAreCountedNotFatal) {
  std::string log = lynx_log(4.0, 4.0, 0.5);
  log.insert(log.find('\n') + 1, "this is not a candump line\n");
  log += "(1700000000.600000) can0 00380065#0300\n";            // feedback with the wrong length
  log += "(1700000000.600000) can0 1FFFFF00#DEADBEEF\n";         // another device's extended id
  log += "(1700000000.600000) can0 123#DEADBEEF\n";              // a standard id: filtered out
  TempDir dir;
  tnr::test::write_text(dir / "base.log", log);
  const auto r = run_tnr("odom '" + (dir / "base.log").string() + "' --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["malformed_lines"], 1);
  EXPECT_EQ(j["wrong_length"], 1);
  EXPECT_EQ(j["ignored"], 0);  // other ids never reach the driver: the bus filters them as the kernel would
  EXPECT_EQ(j["frames"], 4 * 26 + 1);
  EXPECT_NE(r.err.find("line 2"), std::string::npos) << r.err;
  EXPECT_NEAR(j["final"]["x"].get<double>(), 4.0 * 0.5 * kRadius, 1e-4);
}

TEST(TnrOdom, RefusesWhatIsNotALog) {
  EXPECT_EQ(run_tnr("odom can://can0").exit_code, 2);
  EXPECT_EQ(run_tnr("odom /nonexistent/base.log").exit_code, 2);
  EXPECT_EQ(run_tnr("odom x.log --protocol canopen").exit_code, 2);
  TempDir dir;
  tnr::test::write_text(dir / "empty.log", "");
  EXPECT_EQ(run_tnr("odom '" + (dir / "empty.log").string() + "'").exit_code, 2);
}

// A log that measured nothing is not a pose: each way of measuring nothing is refused (exit 2)
// naming its cause, never printed as 0, 0, 0 (issue #20, class 6).
tnr::test::CommandResult odom_of(const TempDir& dir, const std::string& log, const std::string& extra = "") {
  tnr::test::write_text(dir / "base.log", log);
  return run_tnr("odom " + tnr::test::q(dir / "base.log") + " " + extra);
}

TEST(TnrOdom, AVelocityOnlyLogIsRefusedSayingHowToIntegrateTheSpeeds) {
  TempDir dir;
  std::string log;  // Lynx speed feedback (index 2) only: every wheel at 4 rad/s forward for 0.98 s
  for (int k = 0; k < 50; ++k)
    for (int i = 0; i < 4; ++i) {
      char line[96];
      std::snprintf(line, sizeof line, "(1700000000.%06d) can0 %08X#02%s\n", k * 20000, (0x7000u << 7) | kNodes[i],
                    hex_float(static_cast<float>(4.0 * kDirections[i])).c_str());
      log += line;
    }
  auto r = odom_of(dir, log);
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.err.find("wheel speeds but no wheel travel: set `odometry: {source: velocity}`"), std::string::npos) << r.err;
  // Done as it says: the speeds (4 rad/s over 49 intervals of 20 ms) integrate to the distance.
  tnr::test::write_text(dir / "velocity.yaml", "odometry:\n  source: velocity\n");
  r = odom_of(dir, log, "--json --config " + tnr::test::q(dir / "velocity.yaml"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NEAR(nlohmann::json::parse(r.out)["final"]["x"].get<double>(), 4.0 * 0.98 * kRadius, 1e-4);
}

TEST(TnrOdom, AControllerSilentForTheWholeLogIsNamed) {
  TempDir dir;
  const auto r = odom_of(dir, lynx_log(4.0, 4.0, 1.0, [](double, int node) { return node == 3; }));
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.err.find("no feedback from the rear right (id 104) controller in the whole log"), std::string::npos) << r.err;
}

TEST(TnrOdom, ALogWhoseEveryTravelFrameIsMalformedIsRefused) {
  TempDir dir;
  std::string log = lynx_log(4.0, 4.0, 1.0);
  for (std::size_t at = log.find('\n'); at != std::string::npos; at = log.find('\n', at + 3)) log.insert(at, "00");  // 6 bytes
  const auto r = odom_of(dir, log);
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.err.find("no wheel travel frame could be read (204 frames of the wrong length)"), std::string::npos) << r.err;
}

TEST(TnrOdom, ATimeReversedLogIsRefusedNotDrivenBackwards) {
  TempDir dir;
  const std::string log = lynx_log(4.0, 4.0, 1.0);
  std::vector<std::string> lines;
  for (std::size_t a = 0, b; (b = log.find('\n', a)) != std::string::npos; a = b + 1) lines.push_back(log.substr(a, b - a + 1));
  const auto r = odom_of(dir, std::accumulate(lines.rbegin(), lines.rend(), std::string()));
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.err.find("the log's clock steps back"), std::string::npos) << r.err;
}

TEST(TnrOdom, RepeatedControllerIdsInTheConfigAreRefusedNamingTheKey) {
  TempDir dir;
  tnr::test::write_text(dir / "dup.yaml", "nodes: [101, 102, 102, 104]\n");
  const auto r = odom_of(dir, lynx_log(4.0, 4.0, 1.0), "--config " + tnr::test::q(dir / "dup.yaml"));
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.err.find("dup.yaml: nodes: each wheel needs its own controller id (102 is given twice)"), std::string::npos) << r.err;
}

TEST(TnrOdom, AControllerSilentFromHalfWayIsWarnedOfWithTheTimeItStopped) {
  TempDir dir;
  const auto r = odom_of(dir, lynx_log(4.0, 4.0, 3.0, [](double t, int node) { return node == 1 && t > 1.0; }));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("warning: the odometry ends at 1.0"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("feedback_lost"), std::string::npos) << r.err;
}

TEST(TnrBase, DriveOnTheModelFollowsTheCommandAndStops) {
  const auto r = run_tnr("base drive --base sim:// --v 0.5 --w 0 --seconds 2 --yes-the-robot-is-clear --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  // 0.25 s ramp at 2 m/s^2 to 0.5 m/s, then 1.75 s: 0.9375 m, less the wheels' lag.
  EXPECT_NEAR(j["final"]["x"].get<double>(), 0.9375, 0.06);
  EXPECT_NEAR(j["final"]["y"].get<double>(), 0.0, 0.01);
  EXPECT_EQ(j["state"], "stopped");
  EXPECT_EQ(j["faults"], "none");
  EXPECT_EQ(j["write_failures"], 0);
  for (const auto& n : j["nodes"]) EXPECT_NEAR(n["speed_rad_s"].get<double>(), 0.0, 0.6);  // stopping
}

TEST(TnrBase, DriveRefusesWithoutConfirmationOrWithBadCommands) {
  for (const char* args : {"base drive --base sim:// --v 0.5 --w 0 --seconds 1",
                           "base drive --base sim:// --v nan --w 0 --seconds 1 --yes-the-robot-is-clear",
                           "base drive --base sim:// --v 3 --w 0 --seconds 1 --yes-the-robot-is-clear",
                           "base drive --base candump://x.log --v 0 --w 0 --seconds 1 --yes-the-robot-is-clear",
                           "base drive --base bogus://x --v 0 --w 0 --seconds 1 --yes-the-robot-is-clear"}) {
    const auto r = run_tnr(args);
    EXPECT_EQ(r.exit_code, 2) << args << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << args;
  }
}

TEST(TnrBase, StatusListensWithoutWriting) {
  const auto r = run_tnr("base status --base sim:// --seconds 0.5 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["nodes"].size(), 4u);
  for (const auto& n : j["nodes"]) EXPECT_TRUE(n["seen"].get<bool>());
  EXPECT_NEAR(j["battery_v"].get<double>(), 26.5, 0.1);
  EXPECT_EQ(j["state"], "stopped");
}
