// `tnr base record` end to end: the built binary re-records a candump log byte for byte
// (skipping and reporting a malformed line), stops at --seconds of log time, stops cleanly on
// SIGINT during a paced replay, and refuses bad input with exit 2. Live SocketCAN recording
// needs AF_CAN: on a kernel without it the command must say so and exit 1.
#include <gtest/gtest.h>
#include <sys/socket.h>
#include <unistd.h>
#include <sys/wait.h>

#include <chrono>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "test_support.hpp"
#include "tnr/drivers/candump_log.hpp"

namespace tnr {
namespace {

using test::run_shell;

// Frames 0.1 s apart (log time) in candump's own format, written by the driver's writer.
std::string log_text(int frames, double step_s = 0.1) {
  std::string text;
  std::array<char, drivers::candump::kMaxFormattedLength> buf{};
  for (int i = 0; i < frames; ++i) {
    fw::can::Frame f;
    f.can_id = fw::can::kEffFlag | (0x7000u << 7 | static_cast<std::uint32_t>(101 + i % 4));  // Lynx FEEDBACK
    f.len = 5;
    f.data = {2, static_cast<std::uint8_t>(i), 0, 0x80, 0x3F};
    const auto n = drivers::candump::format_line(f, drivers::candump::to_log_time(1700000000.0 + i * step_s),
                                                 "can0", buf);
    text.append(buf.data(), n);
  }
  return text;
}

TEST(TnrBaseRecord, ReRecordsACandumpLogExactly) {
  test::TempDir tmp;
  const std::string good =
      "(1700000000.000100) can0 003035E5#0000803F\n"
      "(1700000000.000200) can0 123#R\n"
      "(1700000000.000300) can0 12345678#R8_E\n"
      "(1700000000.000400) vcan1 20000040#0000000000000000\n"
      "(1700000000.000500) can0 7FF#\n"
      "(1700000000.000600) can0 00380065#0201000000\n"
      "(1700000000.000700) can0 0AB#1122334455667788_C\n"
      "(1700000000.123456789) can0 001#01\n";  // nanoseconds: written back at candump's µs
  const std::size_t cut = good.find('\n', good.find('\n') + 1) + 1;  // after line 2
  const std::string input = good.substr(0, cut) + "(1700000000.000250) can0 12#01\n" + good.substr(cut);
  test::write_text(tmp / "in.log", input);
  const auto r = test::run_tnr("base record --base " + test::shell_quote("candump://" + (tmp / "in.log").string()) +
                               " --out " + test::shell_quote((tmp / "out.log").string()) + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["frames"], 8);
  EXPECT_EQ(j["error_frames"], 1);
  EXPECT_EQ(j["malformed"], 1);
  EXPECT_EQ(j["interrupted"], false);
  EXPECT_NEAR(j["record_seconds"].get<double>(), 0.123356789, 1e-6);
  EXPECT_NE(r.err.find("line 3:"), std::string::npos) << r.err;  // the bad line, by number

  std::string expected = good;
  expected.replace(expected.find(".123456789"), 10, ".123457");
  EXPECT_EQ(test::read_text(tmp / "out.log"), expected);
}

TEST(TnrBaseRecord, SecondsCountLogTimeForALog) {
  test::TempDir tmp;
  test::write_text(tmp / "in.log", log_text(20));  // 1.9 s of log
  const auto r = test::run_tnr("base record --base " + test::shell_quote("candump://" + (tmp / "in.log").string()) +
                               " --out " + test::shell_quote((tmp / "out.log").string()) + " --seconds 0.55 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["frames"], 6);  // t = 0.0 .. 0.5
  EXPECT_EQ(test::read_text(tmp / "out.log"), log_text(6));
}

TEST(TnrBaseRecord, SigintDuringAPacedReplayLeavesWholeLines) {
  test::TempDir tmp;
  test::write_text(tmp / "in.log", log_text(100));  // 9.9 s at logged pace
  const auto start = std::chrono::steady_clock::now();
  const auto r = run_shell("timeout --preserve-status -s INT 1 " + test::shell_quote(tnr::test::cli_path()) + " base record --base " +
                           test::shell_quote("candump://" + (tmp / "in.log").string()) + " --out " +
                           test::shell_quote((tmp / "out.log").string()) + " --speed 1 --json");
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_LT(took, 4.0);
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["interrupted"], true);
  const int frames = j["frames"].get<int>();
  EXPECT_GE(frames, 5);   // ~1 s of a 10 Hz log
  EXPECT_LE(frames, 30);
  EXPECT_EQ(test::read_text(tmp / "out.log"), log_text(frames));
}

TEST(TnrBaseRecord, BadInputExitsTwo) {
  test::TempDir tmp;
  const std::string out = " --out " + test::shell_quote((tmp / "out.log").string());
  const std::vector<std::string> bases = {"udp://1.2.3.4:5", "can://", "candump://", "can0",
                                         "candump://" + (tmp / "missing.log").string(), "can://bad/name"};
  for (const std::string& base : bases) {
    const auto r = test::run_tnr("base record --base " + test::shell_quote(base) + out);
    EXPECT_EQ(r.exit_code, 2) << base << ": " << r.err;
    EXPECT_EQ(r.err.rfind("tnr base record: ", 0), 0u) << r.err;
    EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << "one line: " << r.err;
  }
  EXPECT_EQ(test::run_tnr("base record --out " + test::shell_quote((tmp / "x.log").string())).exit_code, 2);  // no --base
  EXPECT_EQ(test::run_tnr("base record --base can://can0" + out + " --seconds -1").exit_code, 2);
}

TEST(TnrBaseRecord, LiveWithoutAfCanSaysSoAndExitsOne) {
  const int fd = ::socket(PF_CAN, SOCK_RAW, 1 /* CAN_RAW */);
  if (fd >= 0) {
    ::close(fd);
    GTEST_SKIP() << "this kernel has AF_CAN: the no-AF_CAN message cannot be checked here";
  }
  test::TempDir tmp;
  const auto r = test::run_tnr("base record --base can://vcan0 --out " + test::shell_quote((tmp / "out.log").string()) +
                               " --seconds 0.2");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("this kernel has no AF_CAN"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace tnr
