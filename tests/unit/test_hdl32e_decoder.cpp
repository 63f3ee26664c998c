// The decoder against an independent oracle (the npm decoder @foxglove/velodyne-cloud on a
// real HDL-32E packet) and against exact expectations on synthetic packets.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>

#include "synthetic_packets.hpp"
#include "test_support.hpp"
#include "tnr/drivers/hdl32e_decoder.hpp"

namespace hdl = tnr::fw::hdl32e;
using tnr::drivers::DecoderSettings;
using tnr::drivers::DecodeStatus;
using tnr::drivers::Hdl32eDecoder;
using tnr::drivers::PreparedPacket;
using tnr::fw::ReturnKind;
using tnr::fw::Scan;

namespace {

// Decodes every sequence of one packet into `scan`.
DecodeStatus decode_all(Hdl32eDecoder& d, const std::vector<std::uint8_t>& bytes, double stamp, Scan& scan) {
  PreparedPacket p;
  const DecodeStatus s = d.prepare(bytes, stamp, 0.0f, p);
  if (s != DecodeStatus::Ok) return s;
  for (int q = 0; q < p.sequences; ++q) EXPECT_EQ(d.emit(p, q, 0, scan), 32);
  return s;
}

struct OraclePoint {
  double x, y, z, distance;
  int intensity, ring, azimuth;
};

std::vector<OraclePoint> foxglove_oracle() {
  std::ifstream in(tnr::test::data_path("foxglove-velodyne-cloud/HDL32E_PACKET1.points.derived-by-foxglove-npm-1.0.1.csv"));
  std::string line;
  std::getline(in, line);  // index,x,y,z,distance,intensity,ring,azimuth,deltaNs
  std::vector<OraclePoint> out;
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::string f[9];
    for (auto& v : f) std::getline(ss, v, ',');
    out.push_back({std::stod(f[1]), std::stod(f[2]), std::stod(f[3]), std::stod(f[4]), std::stoi(f[5]),
                   std::stoi(f[6]), std::stoi(f[7])});
  }
  return out;
}

}  // namespace

TEST(Hdl32eDecoder, MatchesTheFoxgloveNpmDecoderOnARealPacket) {
  DecoderSettings s;
  s.azimuth_interpolation = tnr::drivers::AzimuthInterpolation::None;  // foxglove uses the block azimuth
  s.min_range_m = 0.0;
  Hdl32eDecoder d(s);
  Scan scan(1000);
  const auto bytes = tnr::test::read_bytes(tnr::test::data_path("foxglove-velodyne-cloud/HDL32E_PACKET1.derived.bin"));
  ASSERT_EQ(decode_all(d, bytes, 42.1, scan), DecodeStatus::Ok);
  const auto oracle = foxglove_oracle();
  ASSERT_EQ(oracle.size(), 382u);
  ASSERT_EQ(scan.size(), oracle.size());
  EXPECT_EQ(d.counters().zero_returns, 2u);
  for (std::size_t i = 0; i < oracle.size(); ++i) {
    const OraclePoint& o = oracle[i];
    EXPECT_NEAR(scan.x()[i], o.x, 1e-5) << i;
    EXPECT_NEAR(scan.y()[i], o.y, 1e-5) << i;
    EXPECT_NEAR(scan.z()[i], o.z, 1e-5) << i;
    EXPECT_NEAR(scan.distance()[i], o.distance, 1e-6) << i;
    EXPECT_EQ(scan.intensity()[i], o.intensity) << i;
    EXPECT_EQ(scan.laser()[i], o.ring) << i;  // foxglove's "ring" is the laser id
    EXPECT_NEAR(scan.azimuth_deg()[i], o.azimuth * 0.01, 1e-4) << i;
  }
  // foxglove's test: the first point exactly.
  EXPECT_NEAR(scan.x()[0], -1.5504857301712036, 1e-6);
  EXPECT_NEAR(scan.y()[0], 1.4397920370101929, 1e-6);
  EXPECT_NEAR(scan.z()[0], -1.254827857017517, 1e-6);
  EXPECT_EQ(scan.ring()[0], 0);
  EXPECT_EQ(scan.ring()[1], 16);  // laser 1 (-9.33 deg) is the 17th beam from the bottom
}

TEST(Hdl32eDecoder, InterpolatesAzimuthByFiringTime) {
  DecoderSettings s;
  s.min_range_m = 0.0;
  Hdl32eDecoder d(s);
  Scan scan(1000);
  const auto bytes = tnr::test::read_bytes(tnr::test::data_path("foxglove-velodyne-cloud/HDL32E_PACKET1.derived.bin"));
  ASSERT_EQ(decode_all(d, bytes, 0.0, scan), DecodeStatus::Ok);
  // Block 0 (22288) to block 1 (22321): 33 units; laser 31 fires 31 x 1.152 us into the 46.08 us block.
  for (std::size_t i = 0; i < scan.size() && scan.azimuth_deg()[i] < 223.0f; ++i) {
    const int j = scan.laser()[i];
    EXPECT_NEAR(scan.azimuth_deg()[i], (22288 + 33.0 * j / 40.0) * 0.01, 1e-4) << "laser " << j;
    const double a = scan.azimuth_deg()[i] * std::numbers::pi / 180.0;
    const double xy = std::hypot(scan.x()[i], scan.y()[i]);
    EXPECT_NEAR(scan.x()[i], xy * std::cos(a), 1e-5);
    EXPECT_NEAR(scan.y()[i], -xy * std::sin(a), 1e-5);
  }
}

TEST(Hdl32eDecoder, PointTimesFollowTheChosenFiringModel) {
  tnr::test::SyntheticStream stream;
  double stamp = 0;
  const auto bytes = stream.next(&stamp);
  const double T = 50.0;
  struct Case {
    tnr::drivers::FiringTiming timing;
    tnr::drivers::PacketStamp ref;
    double (*expected)(double T, int b, int j);
  };
  const Case cases[] = {
      {tnr::drivers::FiringTiming::Sequential, tnr::drivers::PacketStamp::LastFiring,
       [](double t, int b, int j) { return t + (-542.592 + 46.08 * b + 1.152 * j) * 1e-6; }},  // manual App. E
      {tnr::drivers::FiringTiming::Sequential, tnr::drivers::PacketStamp::FirstFiring,
       [](double t, int b, int j) { return t + (46.08 * b + 1.152 * j) * 1e-6; }},  // velodyne_decoder
      {tnr::drivers::FiringTiming::Paired, tnr::drivers::PacketStamp::FirstFiring,
       [](double t, int b, int j) { return t + (46.08 * b + 1.152 * (j / 2)) * 1e-6; }},  // ros-drivers, foxglove
  };
  for (const Case& c : cases) {
    DecoderSettings s;
    s.firing_timing = c.timing;
    s.packet_stamp = c.ref;
    Hdl32eDecoder d(s);
    Scan scan(1000);
    ASSERT_EQ(decode_all(d, bytes, T, scan), DecodeStatus::Ok);
    ASSERT_EQ(scan.size(), 384u);
    for (std::size_t i = 0; i < scan.size(); ++i) {
      const int b = static_cast<int>(i / 32), j = scan.laser()[i];
      EXPECT_NEAR(scan.point(i).time_s, c.expected(T, b, j), 2e-9) << "block " << b << " laser " << j;
    }
  }
}

TEST(Hdl32eDecoder, DualReturnEmitsEachEchoOnceAndSaysWhichItIs) {
  tnr::test::SyntheticStream stream;
  stream.mode = hdl::ReturnMode::Dual;
  // laser 0: one echo (both blocks equal); laser 1: two echoes; laser 2: no last, a strongest; laser 3: none.
  stream.distance = [](std::uint64_t, int j) -> std::uint16_t { return j == 2 || j == 3 ? 0 : 3000; };
  stream.second = [](std::uint64_t, int j) -> std::uint16_t {
    if (j == 0) return 3000;
    if (j == 3) return 0;
    return 1500;
  };
  auto bytes = stream.next();
  DecoderSettings s;
  s.min_range_m = 0;
  Hdl32eDecoder d(s);
  Scan scan(10000);
  PreparedPacket p;
  ASSERT_EQ(d.prepare(bytes, 1.0, 0.0f, p), DecodeStatus::Ok);
  EXPECT_EQ(p.sequences, 6);
  // Laser 0's intensity differs between the blocks (the builder marks the strongest block), so
  // make it equal: one echo means identical distance and intensity.
  for (int s2 = 0; s2 < 6; ++s2) bytes[100 * (2 * s2 + 1) + 6] = bytes[100 * (2 * s2) + 6];
  ASSERT_EQ(d.prepare(bytes, 1.0, 0.0f, p), DecodeStatus::Ok);
  ASSERT_EQ(d.emit(p, 0, 0, scan), 32);
  // Laser 0: one Both point; 1: Last then Strongest; 2: Strongest only; 3: nothing; 4..31: two each.
  ASSERT_EQ(scan.size(), 1u + 2u + 1u + 28u * 2u);
  EXPECT_EQ(scan.laser()[0], 0);
  EXPECT_EQ(scan.ret()[0], ReturnKind::Both);
  EXPECT_EQ(scan.laser()[1], 1);
  EXPECT_EQ(scan.ret()[1], ReturnKind::Last);
  EXPECT_NEAR(scan.distance()[1], 6.0, 1e-6);
  EXPECT_EQ(scan.laser()[2], 1);
  EXPECT_EQ(scan.ret()[2], ReturnKind::Strongest);
  EXPECT_NEAR(scan.distance()[2], 3.0, 1e-6);
  EXPECT_EQ(scan.laser()[3], 2);
  EXPECT_EQ(scan.ret()[3], ReturnKind::Strongest);
  EXPECT_EQ(scan.laser()[4], 4);
  // Both echoes of one firing share its time and azimuth.
  EXPECT_DOUBLE_EQ(scan.point(1).time_s, scan.point(2).time_s);
  EXPECT_FLOAT_EQ(scan.azimuth_deg()[1], scan.azimuth_deg()[2]);
}

TEST(Hdl32eDecoder, RangeLimitsAndZeroDistance) {
  tnr::test::SyntheticStream stream;
  stream.distance = [](std::uint64_t, int j) -> std::uint16_t { return static_cast<std::uint16_t>(j * 50); };  // 0..3.1 m
  const auto bytes = stream.next();
  for (double min_range : {0.0, 0.4, 2.0}) {
    DecoderSettings s;
    s.min_range_m = min_range;
    s.max_range_m = 3.0;
    Hdl32eDecoder d(s);
    Scan scan(1000);
    ASSERT_EQ(decode_all(d, bytes, 0, scan), DecodeStatus::Ok);
    int expected = 0;
    for (int j = 1; j < 32; ++j) expected += j * 0.1 >= min_range - 1e-9 && j * 0.1 <= 3.0 + 1e-9;
    EXPECT_EQ(scan.size(), static_cast<std::size_t>(12 * expected)) << "min_range " << min_range;
    EXPECT_EQ(d.counters().zero_returns, 12u);
    for (float dist : scan.distance()) EXPECT_GE(dist + 1e-6, min_range);
  }
}

TEST(Hdl32eDecoder, AppliesRotationAndDistanceCorrections) {
  tnr::test::SyntheticStream stream;
  const auto bytes = stream.next();
  DecoderSettings s;
  s.azimuth_interpolation = tnr::drivers::AzimuthInterpolation::None;
  s.calibration.lasers[15].rotation_deg = 2.0;  // laser 15 is level (0 deg)
  s.calibration.lasers[15].distance_m = 0.25;
  Hdl32eDecoder d(s);
  Scan scan(1000);
  ASSERT_EQ(decode_all(d, bytes, 0, scan), DecodeStatus::Ok);
  const std::size_t i = 15;  // block 0 (azimuth 0), laser 15
  ASSERT_EQ(scan.laser()[i], 15);
  const double dist = (2500 + 150) * 0.002 + 0.25;
  EXPECT_NEAR(scan.distance()[i], dist, 1e-5);
  EXPECT_NEAR(scan.azimuth_deg()[i], 358.0, 1e-4);  // alpha = azimuth - rot_correction
  EXPECT_NEAR(scan.x()[i], dist * std::cos(-2.0 * std::numbers::pi / 180), 1e-5);
  EXPECT_NEAR(scan.y()[i], -dist * std::sin(-2.0 * std::numbers::pi / 180), 1e-5);  // left of x when alpha < 0
  EXPECT_NEAR(scan.z()[i], 0.0, 1e-6);
}

TEST(Hdl32eDecoder, DropsPacketsItCannotTrustWhole) {
  tnr::test::SyntheticStream stream;
  auto bytes = stream.next();
  Hdl32eDecoder d{DecoderSettings{}};
  PreparedPacket p;
  auto bad = bytes;
  bad[100 * 5 + 1] = 0xDD;
  EXPECT_EQ(d.prepare(bad, 0, 0, p), DecodeStatus::BadBlockFlag);
  bad = bytes;
  bad[1204] = 0x00;
  EXPECT_EQ(d.prepare(bad, 0, 0, p), DecodeStatus::UnknownReturnMode);
  bad = bytes;
  bad[1205] = 0x22;  // a VLP-16 packet
  EXPECT_EQ(d.prepare(bad, 0, 0, p), DecodeStatus::WrongProduct);
  EXPECT_EQ(d.prepare(std::span(bytes).first(1000), 0, 0, p), DecodeStatus::WrongSize);
  // Legacy firmware left the mode byte "reserved": an explicit setting decodes it.
  DecoderSettings legacy;
  legacy.return_mode = tnr::drivers::ReturnModeSetting::Strongest;
  bad = bytes;
  bad[1204] = 0x00;
  bad[1205] = 0x00;
  EXPECT_EQ(Hdl32eDecoder(legacy).prepare(bad, 0, 0, p), DecodeStatus::Ok);
}

TEST(Hdl32eDecoder, FoldsAzimuth36000AndStopsWhenTheScanIsFull) {
  tnr::test::SyntheticStream stream;
  auto bytes = stream.next();
  bytes[2] = 36000 & 0xFF;
  bytes[3] = 36000 >> 8;
  Hdl32eDecoder d{DecoderSettings{}};
  PreparedPacket p;
  ASSERT_EQ(d.prepare(bytes, 0, 0, p), DecodeStatus::Ok);
  EXPECT_EQ(p.azimuth[0], 0);
  EXPECT_EQ(p.raw_azimuth[0], 36000);
  Scan small(10);
  EXPECT_EQ(d.emit(p, 0, 0, small), 10);  // laser 10 did not fit
  EXPECT_TRUE(small.full());
  Scan rest(100);
  EXPECT_EQ(d.emit(p, 0, 10, rest), 32);
  EXPECT_EQ(rest.size(), 22u);
  EXPECT_EQ(rest.laser()[0], 10);
}
