// Revolution assembly on synthetic streams whose every point is known: where scans are cut,
// that no point is lost or duplicated, gaps, silences, capacity and mode changes.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "synthetic_packets.hpp"
#include "tnr/drivers/scan_assembler.hpp"

namespace hdl = tnr::fw::hdl32e;
using tnr::drivers::AssemblerSettings;
using tnr::drivers::DecoderSettings;
using tnr::drivers::ScanAssembler;
using tnr::fw::ScanEnd;

namespace {

struct Collected {
  tnr::fw::ScanInfo info;
  std::vector<float> azimuth;
  std::vector<double> time;
  std::vector<std::uint8_t> laser;
};

class CollectingSink final : public tnr::drivers::ScanSink {
 public:
  void on_scan(tnr::fw::Scan& scan) override {
    Collected c{scan.info(), {}, {}, {}};
    for (std::size_t i = 0; i < scan.size(); ++i) {
      c.azimuth.push_back(scan.azimuth_deg()[i]);
      c.time.push_back(scan.point(i).time_s);
      c.laser.push_back(scan.laser()[i]);
    }
    scans.push_back(std::move(c));
  }
  std::vector<Collected> scans;
};

DecoderSettings exact_decoder() {
  DecoderSettings d;
  d.min_range_m = 0;
  return d;
}

// Feeds `packets` packets of `stream`, skipping those whose index is in `lost`.
void feed(ScanAssembler& a, tnr::test::SyntheticStream& stream, int packets, CollectingSink& sink,
          const std::set<int>& lost = {}) {
  for (int i = 0; i < packets; ++i) {
    if (lost.contains(i)) {
      stream.skip_packet();
      continue;
    }
    double stamp = 0;
    const auto bytes = stream.next(&stamp);
    EXPECT_EQ(a.push(bytes, stamp, sink), tnr::drivers::DecodeStatus::Ok);
  }
}

}  // namespace

TEST(ScanAssembler, CutsAtZeroAzimuthWithNoPointLostOrDuplicated) {
  tnr::test::SyntheticStream stream;
  stream.azimuth = 20000;  // start mid-revolution: the first scan is partial
  ScanAssembler a(exact_decoder(), AssemblerSettings{});
  CollectingSink sink;
  const int packets = 700;  // ~3.9 revolutions at 600 rpm (180.8 packets each)
  feed(a, stream, packets, sink);
  a.flush(sink);

  ASSERT_EQ(sink.scans.size(), 5u);
  std::size_t total = 0;
  for (std::size_t k = 0; k < sink.scans.size(); ++k) {
    const Collected& s = sink.scans[k];
    total += s.azimuth.size();
    EXPECT_EQ(s.info.sequence, k);
    EXPECT_EQ(s.info.complete(), k > 0 && k + 1 < sink.scans.size()) << k;
    EXPECT_EQ(s.info.gaps, 0u);
    for (std::size_t i = 1; i < s.time.size(); ++i) ASSERT_GE(s.time[i], s.time[i - 1]) << "scan " << k;
    if (k > 0) {
      // Each scan starts at the first firing at or past 0 deg; the previous one ended before it.
      EXPECT_LT(s.info.first_azimuth, stream.step_units() + 1) << k;
      EXPECT_GT(sink.scans[k - 1].info.last_azimuth, 36000 - stream.step_units() - 1) << k;
      EXPECT_LT(sink.scans[k - 1].time.back(), s.time.front());
    }
  }
  EXPECT_EQ(sink.scans.front().info.end, ScanEnd::Cut);
  EXPECT_EQ(sink.scans.back().info.end, ScanEnd::EndOfStream);
  EXPECT_EQ(total, static_cast<std::size_t>(packets) * 384u);  // every return, once
  EXPECT_EQ(a.counters().points, total);
  EXPECT_EQ(a.counters().complete_scans, 3u);
  // A whole revolution at 600 rpm: 0.1 s and 2170 firings of 32 lasers.
  const Collected& whole = sink.scans[1];
  EXPECT_NEAR(whole.time.back() - whole.time.front(), 0.1, 0.0002);
  EXPECT_NEAR(static_cast<double>(whole.azimuth.size()) / 32.0, 2170.1, 1.5);
}

TEST(ScanAssembler, APacketSpanningTheCutIsSplitBetweenItsBlocks) {
  for (double cut_deg : {0.0, 90.0, 271.3}) {
    tnr::test::SyntheticStream stream;
    AssemblerSettings settings;
    settings.cut_azimuth_deg = cut_deg;
    ScanAssembler a(exact_decoder(), settings);
    CollectingSink sink;
    feed(a, stream, 400, sink);
    a.flush(sink);
    ASSERT_GE(sink.scans.size(), 3u);
    const double cut = cut_deg * 100.0;
    for (std::size_t k = 1; k < sink.scans.size(); ++k) {
      const auto& prev = sink.scans[k - 1].info;
      const auto& cur = sink.scans[k].info;
      EXPECT_TRUE(cur.starts_at_cut);
      // The boundary lies between the two firing sequences around the cut.
      const double before = std::fmod(cut - prev.last_azimuth + 36000.0, 36000.0);
      const double after = std::fmod(cur.first_azimuth - cut + 36000.0, 36000.0);
      EXPECT_GT(before, 0.0) << "cut " << cut_deg;
      EXPECT_LE(before + after, stream.step_units() + 1.0) << "cut " << cut_deg;
      EXPECT_LT(after, stream.step_units() + 1.0) << "cut " << cut_deg;
    }
    // Somewhere a packet straddled the cut: its first blocks closed one scan, the rest opened the next.
    std::size_t total = 0;
    for (const auto& s : sink.scans) total += s.azimuth.size();
    EXPECT_EQ(total, 400u * 384u);
  }
}

TEST(ScanAssembler, CountsLostPacketsAndEstimatesHowMany) {
  tnr::test::SyntheticStream stream;
  ScanAssembler a(exact_decoder(), AssemblerSettings{});
  CollectingSink sink;
  feed(a, stream, 200, sink, {50, 120, 121, 122});  // one packet, then three in a row
  a.flush(sink);
  EXPECT_EQ(a.counters().gaps, 2u);
  EXPECT_EQ(a.counters().lost_packets, 4u);
  std::uint32_t gaps = 0, lost = 0;
  for (const auto& s : sink.scans) {
    gaps += s.info.gaps;
    lost += s.info.lost_packets;
  }
  EXPECT_EQ(gaps, 2u);
  EXPECT_EQ(lost, 4u);
}

TEST(ScanAssembler, DetectsAGapFromTheAzimuthWhenTimestampsLookContinuous) {
  tnr::test::SyntheticStream stream;
  ScanAssembler a(exact_decoder(), AssemblerSettings{});
  CollectingSink sink;
  feed(a, stream, 20, sink);
  // Three packets' worth of rotation vanish, but the sensor clock does not show it.
  const std::uint32_t ts = stream.timestamp_us;
  stream.skip_packet();
  stream.skip_packet();
  stream.skip_packet();
  stream.timestamp_us = ts;
  feed(a, stream, 20, sink);
  EXPECT_EQ(a.counters().gaps, 1u);
  EXPECT_EQ(a.counters().lost_packets, 3u);
}

TEST(ScanAssembler, ALongSilenceOrAClockJumpEndsTheScan) {
  tnr::test::SyntheticStream stream;
  ScanAssembler a(exact_decoder(), AssemblerSettings{});
  CollectingSink sink;
  feed(a, stream, 50, sink);
  stream.timestamp_us += 500'000;  // the sensor was silent for half a second
  stream.stamp_s += 0.5;
  feed(a, stream, 50, sink);
  ASSERT_EQ(sink.scans.size(), 1u);
  EXPECT_EQ(sink.scans[0].info.end, ScanEnd::Gap);
  stream.timestamp_us -= 300'000;  // the clock went backwards (a replay restarted)
  feed(a, stream, 10, sink);
  a.flush(sink);
  ASSERT_EQ(sink.scans.size(), 3u);
  EXPECT_EQ(sink.scans[1].info.end, ScanEnd::Gap);
  EXPECT_FALSE(sink.scans[1].info.starts_at_cut);
  EXPECT_EQ(a.counters().clock_jumps, 2u);
  EXPECT_EQ(a.counters().gaps, 0u);  // a silence is not a lost packet
  EXPECT_EQ(a.counters().points, 110u * 384u);
}

TEST(ScanAssembler, TheSensorClockWrapsAtTheTopOfTheHour) {
  tnr::test::SyntheticStream stream;
  stream.timestamp_us = hdl::kMicrosecondsPerHour - 5000;
  ScanAssembler a(exact_decoder(), AssemblerSettings{});
  CollectingSink sink;
  feed(a, stream, 30, sink);
  EXPECT_LT(stream.timestamp_us, 20000u);
  EXPECT_EQ(a.counters().gaps, 0u);
  EXPECT_EQ(a.counters().clock_jumps, 0u);
}

TEST(ScanAssembler, AFullBufferSplitsTheScanWithoutLosingPoints) {
  tnr::test::SyntheticStream stream;
  stream.rpm = 0.0;  // a stalled rotor: the azimuth never reaches the cut
  AssemblerSettings settings;
  settings.min_rpm = 1200;  // a small buffer: one revolution at 20 Hz = ~35.4 k points
  settings.max_returns = 1;
  ScanAssembler a(exact_decoder(), settings);
  CollectingSink sink;
  feed(a, stream, 300, sink);
  a.flush(sink);
  ASSERT_EQ(sink.scans.size(), 4u);  // 115200 points / 35.4 k
  std::size_t total = 0;
  for (std::size_t k = 0; k < sink.scans.size(); ++k) {
    total += sink.scans[k].azimuth.size();
    if (k + 1 < sink.scans.size()) {
      EXPECT_EQ(sink.scans[k].info.end, ScanEnd::Capacity);
      EXPECT_EQ(sink.scans[k].azimuth.size(), a.capacity());
    }
    EXPECT_FALSE(sink.scans[k].info.complete());
  }
  EXPECT_EQ(total, 300u * 384u);
}

TEST(ScanAssembler, AReturnModeChangeNeverMixesInOneScan) {
  tnr::test::SyntheticStream stream;
  ScanAssembler a(exact_decoder(), AssemblerSettings{});
  CollectingSink sink;
  feed(a, stream, 30, sink);
  stream.mode = hdl::ReturnMode::Dual;
  feed(a, stream, 30, sink);
  a.flush(sink);
  ASSERT_EQ(sink.scans.size(), 2u);
  EXPECT_EQ(sink.scans[0].info.end, ScanEnd::ModeChange);
  EXPECT_EQ(sink.scans[0].info.return_mode, 0x37);
  EXPECT_EQ(sink.scans[1].info.return_mode, 0x39);
  EXPECT_EQ(sink.scans[1].azimuth.size(), 30u * 6u * 32u);  // equal echoes: one point each
}

TEST(ScanAssembler, DroppedPacketsAreCountedByReason) {
  tnr::test::SyntheticStream stream;
  ScanAssembler a(exact_decoder(), AssemblerSettings{});
  CollectingSink sink;
  auto bytes = stream.next();
  auto bad = bytes;
  bad[0] = 0;
  EXPECT_EQ(a.push(bad, 1.0, sink), tnr::drivers::DecodeStatus::BadBlockFlag);
  EXPECT_EQ(a.push(std::span(bytes).first(512), 1.0, sink), tnr::drivers::DecodeStatus::WrongSize);
  bad = bytes;
  bad[1204] = 0x3A;
  EXPECT_EQ(a.push(bad, 1.0, sink), tnr::drivers::DecodeStatus::UnknownReturnMode);
  EXPECT_EQ(a.counters().dropped(), 3u);
  EXPECT_EQ(a.counters().decoded_packets, 0u);
  EXPECT_EQ(a.counters().packets, 3u);
}

TEST(ScanAssembler, CapacityCoversARevolutionAtTheSlowestSpeed) {
  AssemblerSettings s;
  s.min_rpm = 300;
  s.max_returns = 2;
  // 21701 firings/s x 0.2 s x 64 points, plus 2 %.
  EXPECT_NEAR(static_cast<double>(tnr::drivers::scan_capacity_for(s)), 1e6 / 46.08 * 0.2 * 64 * 1.02, 2);
}

TEST(SensorClock, RemovesReceiveJitterAndFollowsSteps) {
  tnr::drivers::SensorClock clock;
  // Packets every 553 us on the sensor clock; the host stamps them 100-400 us late, irregularly.
  const double delays[] = {300e-6, 120e-6, 400e-6, 100e-6, 250e-6, 100e-6, 380e-6};
  double previous = -1;
  for (int i = 0; i < 7; ++i) {
    const std::uint32_t us = 1'000'000 + 553u * static_cast<std::uint32_t>(i);
    const double record = 5000.0 + us * 1e-6 + delays[i];
    const double t = clock.map(us, record);
    EXPECT_GT(t, previous);
    if (i >= 3) {
      EXPECT_NEAR(t, 5000.0 + us * 1e-6 + 100e-6, 2e-6) << i;  // the smallest delay seen
    }
    previous = t;
  }
  // The host clock is stepped by 2 s: the mapping follows at once.
  const double stepped = clock.map(1'000'000 + 553u * 7, 5002.0 + (1'000'000 + 553 * 7) * 1e-6 + 150e-6);
  EXPECT_NEAR(stepped, 5002.0 + (1'000'000 + 553 * 7) * 1e-6 + 150e-6, 1e-9);
  // Across the top of the hour the sensor clock wraps; time goes on.
  tnr::drivers::SensorClock wrap;
  const double a = wrap.map(hdl::kMicrosecondsPerHour - 300, 100.0);
  const double b = wrap.map(253, 100.000553);
  EXPECT_NEAR(b - a, 553e-6, 1e-9);
}
