// candump -l logs: the line parser on known lines and on broken ones, the writer's exact
// format, writer -> parser round trips, and CandumpBus replaying a file (filters, malformed
// lines with their numbers, pacing, allocation-free steady state).
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "alloc_counter.hpp"
#include "test_support.hpp"
#include "tnr/drivers/candump_log.hpp"
#include "can_test_frames.hpp"
#include "tnr/firmware_iface/can_error.hpp"

namespace tnr::drivers {
namespace {

using candump::Line;
using candump::LineStatus;
using candump::LogTime;
using fw::can::Frame;
using std::chrono::milliseconds;
using Clock = std::chrono::steady_clock;
using test::kEff;
using test::same;
using test::kRtr;
using test::kErr;

Line parse_ok(std::string_view text) {
  Line l;
  const char* why = nullptr;
  EXPECT_EQ(candump::parse_line(text, l, &why), LineStatus::Frame) << text << ": " << (why ? why : "");
  return l;
}

std::string format(const Frame& f, LogTime t, std::string_view iface, int digits = 6) {
  std::array<char, candump::kMaxFormattedLength> buf{};
  const std::size_t n = candump::format_line(f, t, iface, buf, digits);
  return std::string(buf.data(), n);
}


TEST(CandumpParse, ProtocolsExamplePumaSpeedSet) {
  const Line l = parse_ok("(1700000000.123456) vcan0 02020482#F964F202");
  EXPECT_EQ(l.frame.frame.can_id, kEff | 0x02020482u);
  EXPECT_TRUE(l.frame.frame.extended());
  EXPECT_FALSE(l.frame.frame.remote());
  EXPECT_FALSE(l.frame.frame.error());
  ASSERT_EQ(l.frame.frame.len, 4);
  EXPECT_EQ(l.frame.frame.data[0], 0xF9);
  EXPECT_EQ(l.frame.frame.data[1], 0x64);
  EXPECT_EQ(l.frame.frame.data[2], 0xF2);
  EXPECT_EQ(l.frame.frame.data[3], 0x02);
  EXPECT_EQ(l.frame.frame.data[4], 0);
  EXPECT_EQ(l.interface, "vcan0");
  EXPECT_EQ(l.time, (LogTime{1700000000u, 123456000u}));
  EXPECT_NEAR(l.frame.stamp_s, 1700000000.123456, 1e-6);
  // 16.16 little-endian: 0x02F264F9 / 65536 = 754.39 RPM, as docs/protocols.md says.
  const std::int32_t raw = static_cast<std::int32_t>(l.frame.frame.data[0] | l.frame.frame.data[1] << 8 |
                                                     l.frame.frame.data[2] << 16 | l.frame.frame.data[3] << 24);
  EXPECT_NEAR(raw / 65536.0, 754.4, 0.05);
}

TEST(CandumpParse, StandardEmptyRemoteRawDlcAndSeparators) {
  Line l = parse_ok("(0000000000.000000) can0 123#DEADBEEF");
  EXPECT_EQ(l.frame.frame.can_id, 0x123u);
  EXPECT_EQ(l.frame.frame.len, 4);
  EXPECT_EQ(l.frame.frame.data[3], 0xEF);
  EXPECT_EQ(l.time, (LogTime{0, 0}));

  l = parse_ok("(0000000001.000001) can0 7FF#");
  EXPECT_EQ(l.frame.frame.can_id, 0x7FFu);
  EXPECT_EQ(l.frame.frame.len, 0);

  l = parse_ok("(0000000001.000001) can0 123#R");
  EXPECT_EQ(l.frame.frame.can_id, kRtr | 0x123u);
  EXPECT_EQ(l.frame.frame.len, 0);
  l = parse_ok("(0000000001.000001) can0 12345678#R7");
  EXPECT_EQ(l.frame.frame.can_id, kEff | kRtr | 0x12345678u);
  EXPECT_EQ(l.frame.frame.len, 7);
  l = parse_ok("(0000000001.000001) can0 123#r8_F");
  EXPECT_EQ(l.frame.frame.len, 8);
  EXPECT_EQ(l.frame.frame.len8_dlc, 15);

  l = parse_ok("(0000000001.000001) can0 00000123#1122334455667788_E");  // 8 digits: extended, even if small
  EXPECT_EQ(l.frame.frame.can_id, kEff | 0x123u);
  EXPECT_EQ(l.frame.frame.len, 8);
  EXPECT_EQ(l.frame.frame.len8_dlc, 14);
  EXPECT_EQ(l.frame.frame.data[7], 0x88);

  l = parse_ok("(0000000001.000001) can0 123#11.22.3a");  // '.' separators, lowercase
  EXPECT_EQ(l.frame.frame.len, 3);
  EXPECT_EQ(l.frame.frame.data[2], 0x3A);
}

TEST(CandumpParse, ErrorFramesKeepTheErrorFlagAndNoEff) {
  const Line l = parse_ok("(1700000000.000100) can0 20000044#0004000000000000");
  EXPECT_TRUE(l.frame.frame.error());
  EXPECT_FALSE(l.frame.frame.extended());
  EXPECT_EQ(l.frame.frame.can_id, kErr | fw::can::kErrBusOff | fw::can::kErrController);
  EXPECT_EQ(l.frame.frame.len, 8);
  EXPECT_EQ(l.frame.frame.data[1], fw::can::kCtrlRxWarn);
}

TEST(CandumpParse, TimesInterfacesAndLineEndings) {
  Line l = parse_ok("(1700000000.123456789) can0 123#01\n");  // nanoseconds
  EXPECT_EQ(l.time, (LogTime{1700000000u, 123456789u}));
  l = parse_ok("(12.5) can0 123#01\r\n");  // zero-based, short fraction
  EXPECT_EQ(l.time, (LogTime{12u, 500000000u}));
  EXPECT_DOUBLE_EQ(l.frame.stamp_s, 12.5);
  l = parse_ok("(1700000000.123456)    vcan1 123#01");  // candump -L pads names to one width
  EXPECT_EQ(l.interface, "vcan1");
  l = parse_ok("(1700000000.123456) abcdefghijklmno 123#01");  // 15 characters: the kernel's most
  EXPECT_EQ(l.interface, "abcdefghijklmno");
}

TEST(CandumpParse, BlankCommentAndDropcountLinesAreSkipped) {
  Line l;
  for (const char* text : {"", "   ", "\n", "# a comment", "DROPCOUNT: dropped 3 CAN frames on 'can0' socket (total drops 3)"}) {
    EXPECT_EQ(candump::parse_line(text, l), LineStatus::Skip) << text;
  }
}

TEST(CandumpParse, CanFdIsReportedAsUnsupported) {
  Line l;
  const char* why = nullptr;
  EXPECT_EQ(candump::parse_line("(1700000000.123456) can0 123##1DEADBEEF", l, &why), LineStatus::CanFd);
  ASSERT_NE(why, nullptr);
  EXPECT_NE(std::string(why).find("CAN FD"), std::string::npos);
}

TEST(CandumpParse, MalformedLinesSayWhy) {
  const char* bad[] = {
      "1700000000.123456 can0 123#01",          // no parentheses
      "(1700000000.123456 can0 123#01",         // no ')'
      "(.123456) can0 123#01",                  // no seconds
      "(1700000000) can0 123#01",               // no fraction
      "(1700000000.) can0 123#01",              // empty fraction
      "(1700000000.1234567890) can0 123#01",    // 10 fraction digits
      "(99999999999999999999.0) can0 123#01",   // seconds overflow 64 bits
      "(1700000000.123456)can0 123#01",         // no space after the time
      "(1700000000.123456) can0",               // no frame
      "(1700000000.123456) can0 ",              // no frame
      "(1700000000.123456) abcdefghijklmnop 123#01",  // 16-character interface
      "(1700000000.123456) can0 12#01",         // 2-digit id
      "(1700000000.123456) can0 1234#01",       // 4-digit id
      "(1700000000.123456) can0 12345#01",      // 5 digits (CAN XL): not classic CAN
      "(1700000000.123456) can0 800#01",        // standard id above 7FF
      "(1700000000.123456) can0 40000000#01",   // extended id above 1FFFFFFF
      "(1700000000.123456) can0 A0000001#01",   // error flag with the EFF bit
      "(1700000000.123456) can0 12G#01",        // id not hex
      "(1700000000.123456) can0 123",           // no '#'
      "(1700000000.123456) can0 123#0",         // odd digits
      "(1700000000.123456) can0 123#0G",        // not hex
      "(1700000000.123456) can0 123#112233445566778899",  // 9 bytes
      "(1700000000.123456) can0 123#1122_E",    // raw DLC with fewer than 8 bytes
      "(1700000000.123456) can0 123#1122334455667788_8",  // raw DLC must be 9..F
      "(1700000000.123456) can0 123#1122334455667788_",   // raw DLC missing
      "(1700000000.123456) can0 123#R9",        // remote length above 8
      "(1700000000.123456) can0 123#R7_E",      // raw DLC on a remote frame below 8
      "(1700000000.123456) can0 123#RX",        // remote length not a digit
      "(1700000000.123456) can0 123#01 extra",  // text after the frame
  };
  for (const char* text : bad) {
    Line l;
    const char* why = nullptr;
    EXPECT_EQ(candump::parse_line(text, l, &why), LineStatus::Malformed) << text;
    EXPECT_NE(why, nullptr) << text;
    EXPECT_TRUE(same(l.frame.frame, Frame{})) << text;  // nothing half-filled
  }
  Line l;
  const std::string with_nul("(1700000000.123456) can0 123#01\0" "02", 34);
  EXPECT_EQ(candump::parse_line(with_nul, l), LineStatus::Malformed);
  // Found by fuzz_candump_parser: a name the writer cannot write back is refused on reading too.
  const std::string nul_name("(1700000000.123456) vca\0\0 02020482#F964F202", 44);
  EXPECT_EQ(candump::parse_line(nul_name, l), LineStatus::Malformed);
  EXPECT_EQ(candump::parse_line("(1700000000.123456) can/0 123#01", l), LineStatus::Malformed);
  EXPECT_EQ(candump::parse_line("(1700000000.123456) can:0 123#01", l), LineStatus::Malformed);
}

TEST(CandumpFormat, WritesExactlyWhatCandumpWrites) {
  Frame puma;
  puma.can_id = kEff | 0x02020482u;
  puma.len = 4;
  puma.data = {0xF9, 0x64, 0xF2, 0x02};
  EXPECT_EQ(format(puma, {1700000000u, 123456000u}, "vcan0"), "(1700000000.123456) vcan0 02020482#F964F202\n");
  EXPECT_EQ(format(puma, {1700000000u, 123456789u}, "vcan0", 9), "(1700000000.123456789) vcan0 02020482#F964F202\n");
  EXPECT_EQ(format(puma, {1700000000u, 999999600u}, "vcan0"), "(1700000001.000000) vcan0 02020482#F964F202\n");

  Frame sff;
  sff.can_id = 0x0AB;
  EXPECT_EQ(format(sff, {1, 1000}, "can0"), "(0000000001.000001) can0 0AB#\n");
  sff.can_id = 0x123 | kRtr;
  sff.len = 7;
  EXPECT_EQ(format(sff, {0, 0}, "can0"), "(0000000000.000000) can0 123#R7\n");
  sff.len = 0;
  EXPECT_EQ(format(sff, {0, 0}, "can0"), "(0000000000.000000) can0 123#R\n");

  Frame raw;
  raw.can_id = 0x7FF;
  raw.len = 8;
  raw.len8_dlc = 0xC;
  raw.data = {0xde, 0xad, 0xbe, 0xef, 0x01, 0x23, 0x45, 0x67};
  EXPECT_EQ(format(raw, {0, 0}, "can0"), "(0000000000.000000) can0 7FF#DEADBEEF01234567_C\n");

  const Frame err = fw::can::make_error_frame(fw::can::kErrBusOff);
  EXPECT_EQ(format(err, {0, 0}, "can0").substr(25, 9), "20000040#");

  // Refused: bad interface names, odd digit counts, a short buffer.
  std::array<char, candump::kMaxFormattedLength> buf{};
  EXPECT_EQ(candump::format_line(puma, {}, "", buf), 0u);
  EXPECT_EQ(candump::format_line(puma, {}, "can 0", buf), 0u);
  EXPECT_EQ(candump::format_line(puma, {}, std::string_view("can\0", 4), buf), 0u);
  EXPECT_EQ(candump::format_line(puma, {}, "abcdefghijklmnop", buf), 0u);
  EXPECT_EQ(candump::format_line(puma, {}, "can0", buf, 3), 0u);
  EXPECT_EQ(candump::format_line(puma, {}, "can0", std::span<char>(buf.data(), 10)), 0u);
}

TEST(CandumpFormat, LogTimeFromDoubleRoundsToTheNanosecond) {
  EXPECT_EQ(candump::to_log_time(1700000000.123456), (LogTime{1700000000u, 123456001u}));  // the double's error
  EXPECT_EQ(candump::to_log_time(0.5), (LogTime{0, 500000000u}));
  EXPECT_EQ(candump::to_log_time(-3), (LogTime{}));
  EXPECT_EQ(candump::to_log_time(std::nan("")), (LogTime{}));
  EXPECT_EQ(candump::to_log_time(2.9999999999), (LogTime{3, 0}));
  // A µs log re-written from doubles is exact: the error is far below half a microsecond.
  Frame f;
  EXPECT_EQ(format(f, candump::to_log_time(1700000000.123456), "can0").substr(0, 19), "(1700000000.123456)");
}

TEST(CandumpFormat, WriterToParserRoundTripsEveryKindOfFrame) {
  std::uint32_t x = 99;
  auto next = [&] { return x = x * 1664525u + 1013904223u; };
  for (int i = 0; i < 20000; ++i) {
    Frame f;
    switch (next() % 4) {
      case 0: f.can_id = next() & fw::can::kSffMask; break;
      case 1: f.can_id = kEff | (next() & fw::can::kEffMask); break;
      case 2: f.can_id = kErr | (next() & 0x3FF); break;
      default: f.can_id = kRtr | ((next() & 1) ? kEff | (next() & fw::can::kEffMask) : next() & fw::can::kSffMask); break;
    }
    f.len = static_cast<std::uint8_t>(next() % 9);
    if (!f.remote()) {
      for (int k = 0; k < f.len; ++k) f.data[k] = static_cast<std::uint8_t>(next());
    }
    if (f.len == 8 && next() % 2) f.len8_dlc = static_cast<std::uint8_t>(9 + next() % 7);
    const LogTime t{next() % 4000000000u, next() % 1000000000u};
    const std::string text = format(f, t, "can1", 9);
    ASSERT_FALSE(text.empty());
    const Line l = parse_ok(text);
    ASSERT_TRUE(same(l.frame.frame, f)) << text;
    ASSERT_EQ(l.time, t) << text;
    ASSERT_EQ(l.interface, "can1");
  }
}

TEST(CandumpFormat, ParseAndFormatDoNotAllocate) {
  Line l;
  std::array<char, candump::kMaxFormattedLength> buf{};
  test::AllocationCounter c;
  std::size_t total = 0;
  for (int i = 0; i < 1000; ++i) {
    EXPECT_EQ(candump::parse_line("(1700000000.123456) vcan0 02020482#F964F202", l), LineStatus::Frame);
    EXPECT_EQ(candump::parse_line("(1700000000.123456) vcan0 0202048#F964F202", l), LineStatus::Malformed);
    total += candump::format_line(l.frame.frame, l.time, "vcan0", buf);
  }
  EXPECT_EQ(c.count(), 0u);
  EXPECT_GT(total, 0u);
}

// ---------------------------------------------------------------------------------------------
// CandumpBus

CanOpenResult open_log(const std::filesystem::path& file, const CanBusOptions& o = {}) {
  CanOpenResult r = open_can_bus("candump://" + file.string(), o);
  EXPECT_NE(r.bus, nullptr) << r.error;
  return r;
}

TEST(CandumpBus, ReplaysFramesWithLogTimesAndReportsMalformedLinesByNumber) {
  test::TempDir dir;
  test::write_text(dir / "a.log",
                   "(1700000000.000100) can0 003035E5#0000803F\n"
                   "(1700000000.000200) can0 123#R\n"
                   "(1700000000.000300) can0 12#01\n"         // line 3: bad id
                   "\n"                                       // line 4: blank, skipped silently
                   "(1700000000.000400) can1 20000040#0000000000000000\n"
                   "(1700000000.000500) can0 123##1DEADBEEF\n"  // line 6: CAN FD
                   "(1700000000.000600) can0 7FF#0102");        // no final newline
  CanOpenResult r = open_log(dir / "a.log");
  ASSERT_NE(r.bus, nullptr);
  auto* log = dynamic_cast<CandumpBus*>(r.bus.get());
  ASSERT_NE(log, nullptr);
  EXPECT_EQ(r.bus->uri(), "candump://" + (dir / "a.log").string());
  TimedFrame t;
  ASSERT_EQ(r.bus->read(t, milliseconds(0)), CanReadStatus::Frame);
  EXPECT_EQ(t.frame.can_id, kEff | 0x003035E5u);
  EXPECT_DOUBLE_EQ(t.stamp_s, 1700000000.0001);
  EXPECT_EQ(log->interface_name(), "can0");
  ASSERT_EQ(r.bus->read(t, milliseconds(0)), CanReadStatus::Frame);
  EXPECT_EQ(t.frame.can_id, kRtr | 0x123u);
  EXPECT_EQ(r.bus->counters().malformed, 0u);
  ASSERT_EQ(r.bus->read(t, milliseconds(0)), CanReadStatus::Frame);  // past line 3
  EXPECT_TRUE(t.frame.error());
  EXPECT_EQ(log->interface_name(), "can1");
  EXPECT_EQ(log->last_time(), (LogTime{1700000000u, 400000u}));
  EXPECT_EQ(r.bus->counters().malformed, 1u);
  EXPECT_NE(r.bus->message().find("line 3:"), std::string_view::npos) << r.bus->message();
  ASSERT_EQ(r.bus->read(t, milliseconds(0)), CanReadStatus::Frame);  // past line 6
  EXPECT_EQ(t.frame.can_id, 0x7FFu);
  EXPECT_EQ(t.frame.len, 2);
  EXPECT_EQ(r.bus->counters().malformed, 2u);
  EXPECT_EQ(log->fd_lines(), 1u);
  EXPECT_NE(r.bus->message().find("line 6: a CAN FD frame"), std::string_view::npos) << r.bus->message();
  EXPECT_EQ(r.bus->read(t, milliseconds(0)), CanReadStatus::EndOfStream);
  EXPECT_EQ(r.bus->read(t, milliseconds(0)), CanReadStatus::EndOfStream);
  EXPECT_EQ(r.bus->counters().frames_in, 4u);
  EXPECT_EQ(r.bus->counters().error_frames, 1u);
  EXPECT_EQ(log->lines(), 7u);

  EXPECT_FALSE(r.bus->write(t.frame));  // read-only
  EXPECT_EQ(r.bus->counters().write_failures, 1u);
}

TEST(CandumpBus, ARunOfBadLinesIsReportedWhole) {
  test::TempDir dir;
  test::write_text(dir / "b.log",
                   "(1.000000) can0 123#01\n"
                   "garbage\n"
                   "(2.0) can0 123#0\n" +
                       std::string(400, 'x') + "\n"  // longer than the line buffer
                       "(3.000000) can0 321#02\n");
  CanOpenResult r = open_log(dir / "b.log");
  ASSERT_NE(r.bus, nullptr);
  TimedFrame t;
  ASSERT_EQ(r.bus->read(t, milliseconds(0)), CanReadStatus::Frame);
  ASSERT_EQ(r.bus->read(t, milliseconds(0)), CanReadStatus::Frame);
  EXPECT_EQ(t.frame.can_id, 0x321u);
  EXPECT_EQ(r.bus->counters().malformed, 3u);
  EXPECT_EQ(r.bus->message(), "line 2: expected '(' and a time at the start (and 2 more malformed lines up to line 4)");
}

TEST(CandumpBus, FiltersApplyToTheLog) {
  test::TempDir dir;
  test::write_text(dir / "c.log",
                   "(1.0) can0 003035E5#01\n"
                   "(1.1) can0 003035E6#02\n"
                   "(1.2) can0 5E5#03\n"
                   "(1.3) can0 20000002#0000000000000000\n"  // lost arbitration: not asked for
                   "(1.4) can0 20000040#0000000000000000\n");
  CanBusOptions o;
  o.filters = {{kEff | 0x003035E5u, fw::can::kEffMask | kEff | kRtr}};
  CanOpenResult r = open_log(dir / "c.log", o);
  ASSERT_NE(r.bus, nullptr);
  TimedFrame t;
  ASSERT_EQ(r.bus->read(t, milliseconds(0)), CanReadStatus::Frame);
  EXPECT_EQ(t.frame.data[0], 1);
  ASSERT_EQ(r.bus->read(t, milliseconds(0)), CanReadStatus::Frame);
  EXPECT_EQ(t.frame.can_id, kErr | fw::can::kErrBusOff);
  EXPECT_EQ(r.bus->read(t, milliseconds(0)), CanReadStatus::EndOfStream);
  EXPECT_EQ(dynamic_cast<CandumpBus&>(*r.bus).filtered(), 3u);
}

TEST(CandumpBus, AFileThatCannotBeOpenedIsBadInput) {
  test::TempDir dir;
  CanOpenResult r = open_can_bus("candump://" + (dir / "missing.log").string(), {});
  EXPECT_EQ(r.bus, nullptr);
  EXPECT_TRUE(r.bad_input);
  EXPECT_NE(r.error.find("missing.log"), std::string::npos);
  EXPECT_NE(r.error.find("No such file"), std::string::npos) << r.error;
  r = open_can_bus("candump://" + dir.path().string(), {});
  EXPECT_EQ(r.bus, nullptr);
  EXPECT_TRUE(r.bad_input);
  EXPECT_NE(r.error.find("directory"), std::string::npos) << r.error;
}

std::string paced_log(double step_s, int frames) {
  std::string text;
  std::array<char, candump::kMaxFormattedLength> buf{};
  Frame f;
  f.can_id = 0x100;
  for (int i = 0; i < frames; ++i) {
    const auto n = candump::format_line(f, candump::to_log_time(1700000000.0 + i * step_s), "can0", buf);
    text.append(buf.data(), n);
  }
  return text;
}

double replay_seconds(const std::filesystem::path& file, double speed, int& frames) {
  CanBusOptions o;
  o.replay_speed = speed;
  CanOpenResult r = open_log(file, o);
  TimedFrame t;
  frames = 0;
  const auto start = Clock::now();
  CanReadStatus s;
  while ((s = r.bus->read(t, milliseconds(1000))) != CanReadStatus::EndOfStream) {
    if (s == CanReadStatus::Frame) ++frames;
  }
  return std::chrono::duration<double>(Clock::now() - start).count();
}

TEST(CandumpBus, ReplayKeepsTheLoggedPaceScaledBySpeed) {
  test::TempDir dir;
  test::write_text(dir / "p.log", paced_log(0.05, 7));  // 0.3 s of log
  int frames = 0;
  const double at_1 = replay_seconds(dir / "p.log", 1.0, frames);
  EXPECT_EQ(frames, 7);
  EXPECT_GE(at_1, 0.295);
  EXPECT_LT(at_1, 0.45);
  const double at_2 = replay_seconds(dir / "p.log", 2.0, frames);
  EXPECT_GE(at_2, 0.145);
  EXPECT_LT(at_2, 0.30);
  const double fast = replay_seconds(dir / "p.log", 0.0, frames);
  EXPECT_LT(fast, 0.05);
  std::printf("[          ] 0.3 s of log replayed in %.3f s at 1x, %.3f s at 2x, %.4f s at 0 (fast)\n", at_1, at_2,
              fast);
}

TEST(CandumpBus, AFrameNotYetDueTimesOutAndIsKept) {
  test::TempDir dir;
  test::write_text(dir / "slow.log", paced_log(0.5, 2));
  CanBusOptions o;
  o.replay_speed = 1;
  CanOpenResult r = open_log(dir / "slow.log", o);
  TimedFrame t;
  ASSERT_EQ(r.bus->read(t, milliseconds(20)), CanReadStatus::Frame);
  const auto start = Clock::now();
  EXPECT_EQ(r.bus->read(t, milliseconds(50)), CanReadStatus::Timeout);
  const double waited = std::chrono::duration<double>(Clock::now() - start).count();
  EXPECT_GE(waited, 0.049);
  EXPECT_LT(waited, 0.3);
  ASSERT_EQ(r.bus->read(t, milliseconds(2000)), CanReadStatus::Frame);
  EXPECT_GE(std::chrono::duration<double>(Clock::now() - start).count(), 0.45);
  EXPECT_NEAR(t.stamp_s, 1700000000.5, 1e-6);
  EXPECT_EQ(r.bus->read(t, milliseconds(0)), CanReadStatus::EndOfStream);
}

TEST(CandumpBus, SteadyStateReadsAllocateNothingEvenPastBadLines) {
  test::TempDir dir;
  std::string text;
  for (int i = 0; i < 20000; ++i) {
    text += "(1700000000." + std::to_string(100000 + i) + ") can0 02021540#00010000\n";
    if (i % 1000 == 500) text += "(1700000000.1) can0 0202154#00\n";  // malformed
  }
  test::write_text(dir / "big.log", text);
  CanOpenResult r = open_log(dir / "big.log");
  TimedFrame t;
  ASSERT_EQ(r.bus->read(t, milliseconds(0)), CanReadStatus::Frame);
  std::uint64_t n = 1;
  test::AllocationCounter c;
  const auto start = Clock::now();
  while (r.bus->read(t, milliseconds(0)) == CanReadStatus::Frame) ++n;
  const double s = std::chrono::duration<double>(Clock::now() - start).count();
  EXPECT_EQ(c.count(), 0u);
  EXPECT_EQ(n, 20000u);
  EXPECT_EQ(r.bus->counters().malformed, 20u);
  std::printf("[          ] candump replay: %.0f lines/s\n", static_cast<double>(n) / s);
}

TEST(CandumpWriter, WritesAFileTheBusReadsBackIdentically) {
  test::TempDir dir;
  CandumpWriterOpenResult w = CandumpWriter::open((dir / "w.log").string());
  ASSERT_NE(w.writer, nullptr) << w.error;
  Frame a;
  a.can_id = kEff | 0x02020482u;
  a.len = 4;
  a.data = {0xF9, 0x64, 0xF2, 0x02};
  Frame b = fw::can::make_error_frame(fw::can::kErrController, fw::can::kCtrlTxPassive);
  ASSERT_TRUE(w.writer->write(TimedFrame{a, 1700000000.123456}, "vcan0"));
  test::AllocationCounter c;
  for (int i = 0; i < 100; ++i) ASSERT_TRUE(w.writer->write(b, LogTime{1700000001u, 5000u}, "vcan0"));
  EXPECT_EQ(c.count(), 0u);
  EXPECT_FALSE(w.writer->write(a, {}, "bad name"));
  EXPECT_NE(w.writer->message().find("interface"), std::string_view::npos);
  ASSERT_TRUE(w.writer->close());
  EXPECT_TRUE(w.writer->close());
  EXPECT_FALSE(w.writer->write(a, {}, "vcan0"));
  EXPECT_EQ(w.writer->lines(), 101u);

  const std::string text = test::read_text(dir / "w.log");
  EXPECT_EQ(text.substr(0, 44), "(1700000000.123456) vcan0 02020482#F964F202\n");
  CanOpenResult r = open_log(dir / "w.log");
  TimedFrame t;
  ASSERT_EQ(r.bus->read(t, milliseconds(0)), CanReadStatus::Frame);
  EXPECT_TRUE(same(t.frame, a));
  int errors = 0;
  while (r.bus->read(t, milliseconds(0)) == CanReadStatus::Frame) errors += same(t.frame, b);
  EXPECT_EQ(errors, 100);
  EXPECT_EQ(r.bus->counters().malformed, 0u);

  EXPECT_EQ(CandumpWriter::open((dir / "no-such-dir" / "x.log").string()).writer, nullptr);
}

}  // namespace
}  // namespace tnr::drivers
