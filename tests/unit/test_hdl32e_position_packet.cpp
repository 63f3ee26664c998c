// Position packets from the real monterey capture (HDL-32E): the first packet's raw IMU
// words are known (PROVENANCE.md), and the SI conversions follow the manual's scales.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "test_support.hpp"
#include "tnr/drivers/lidar_source.hpp"
#include "tnr/firmware_iface/hdl32e_position_packet.hpp"
#include "tnr/firmware_iface/nmea.hpp"

namespace hdl = tnr::fw::hdl32e;
using namespace std::chrono_literals;

namespace {
// The monterey capture's position packets, in order.
std::vector<tnr::drivers::LidarPacket> monterey_position_packets() {
  auto opened = tnr::drivers::open_lidar_source(tnr::test::monterey_pcap().string(), {});
  EXPECT_TRUE(opened.source) << opened.error;
  std::vector<tnr::drivers::LidarPacket> out;
  tnr::drivers::LidarPacket p;
  while (opened.source && opened.source->read(p, 0ms) == tnr::drivers::ReadStatus::Packet)
    if (p.kind == tnr::drivers::LidarPacketKind::Position) out.push_back(p);
  return out;
}
}  // namespace

// The units' mounting (specific_force): each axis is sensed by two units, and on the real
// monterey capture (a car at rest) the two readings of every axis agree, gravity on z. The
// simulator's first mounting (unit 0 on x/y, unit 1 on y/z) put +g on x and y at once here.
TEST(Hdl32ePositionPacket, TheRealCapturesTwoReadingsOfEachAxisAgreeWithGravityOnZ) {
  const auto packets = monterey_position_packets();
  double z = 0, dz = 0, dx = 0, dy = 0;
  hdl::PositionPacket p;
  for (const auto& packet : packets) {
    ASSERT_EQ(hdl::parse_position_packet(packet.payload(), p), hdl::PositionPacketStatus::Ok);
    const hdl::ImuReading u0 = hdl::to_si(p.imu[0]), u1 = hdl::to_si(p.imu[1]), u2 = hdl::to_si(p.imu[2]);
    z += hdl::specific_force(p).z / static_cast<double>(packets.size());
    dz += std::abs(u0.accel_x_m_s2 - u1.accel_x_m_s2) / static_cast<double>(packets.size());
    dx += std::abs(u0.accel_y_m_s2 + u2.accel_x_m_s2) / static_cast<double>(packets.size());
    dy += std::abs(u1.accel_y_m_s2 - u2.accel_y_m_s2) / static_cast<double>(packets.size());
  }
  EXPECT_NEAR(z, 9.4, 0.4);  // MEMS at ~1 g; the capture's median magnitude is 0.968 g
  EXPECT_LT(dz, 0.5);
  EXPECT_LT(dx, 0.5);
  EXPECT_LT(dy, 0.5);
}

TEST(Hdl32ePositionPacket, SetImuWritesWhatSpecificForceAndAngularRateReadBack) {
  hdl::PositionPacket p;
  hdl::set_imu(p, {1.5, -2.0, 9.7}, {0.1, -0.2, 0.3});
  const hdl::ImuVector f = hdl::specific_force(p), w = hdl::angular_rate(p);
  const double a = 0.5 * 0.001221 * 9.80665, r = 0.5 * 0.09766 * std::numbers::pi / 180;  // half an LSB
  EXPECT_NEAR(f.x, 1.5, a);
  EXPECT_NEAR(f.y, -2.0, a);
  EXPECT_NEAR(f.z, 9.7, a);
  EXPECT_NEAR(w.x, 0.1, r);
  EXPECT_NEAR(w.y, -0.2, r);
  EXPECT_NEAR(w.z, 0.3, r);
  hdl::set_imu(p, {0, 0, 100.0}, {});  // beyond 12 bits: clamped, not wrapped
  EXPECT_EQ(p.imu[0].accel_x, 2047);
}

TEST(Hdl32ePositionPacket, SignExtendsTwelveBitFields) {
  EXPECT_EQ(hdl::sign_extend_12(0x0000), 0);
  EXPECT_EQ(hdl::sign_extend_12(0x07FF), 2047);
  EXPECT_EQ(hdl::sign_extend_12(0x0800), -2048);
  EXPECT_EQ(hdl::sign_extend_12(0x0FFF), -1);
  EXPECT_EQ(hdl::sign_extend_12(0x3FBB), -69);  // the top nibble carries no value
}

TEST(Hdl32ePositionPacket, DecodesTheRealMontereyPackets) {
  const auto packets = monterey_position_packets();
  ASSERT_EQ(packets.size(), 299u);
  hdl::PositionPacket p;
  ASSERT_EQ(hdl::parse_position_packet(packets[0].payload(), p), hdl::PositionPacketStatus::Ok);
  // First packet, signed 12-bit (PROVENANCE.md): gyro1 -69, temp1 68, ax1 764, ay1 4, ...
  EXPECT_EQ(p.imu[0].gyro, -69);
  EXPECT_EQ(p.imu[0].temperature, 68);
  EXPECT_EQ(p.imu[0].accel_x, 764);
  EXPECT_EQ(p.imu[0].accel_y, 4);
  EXPECT_EQ(p.imu[1].gyro, -36);
  EXPECT_EQ(p.imu[1].temperature, 84);
  EXPECT_EQ(p.imu[1].accel_x, 762);
  EXPECT_EQ(p.imu[1].accel_y, -43);
  EXPECT_EQ(p.imu[2].gyro, -315);
  EXPECT_EQ(p.imu[2].temperature, 113);
  EXPECT_EQ(p.imu[2].accel_x, 8);
  EXPECT_EQ(p.imu[2].accel_y, -44);
  EXPECT_EQ(p.timestamp_us, 393210381u);
  EXPECT_EQ(p.sentence(), "$GPRMC,220632,A,3707.8324,N,12139.2864,W,000.0,144.7,111212,013.8,E,D*09");

  const hdl::ImuReading si = hdl::to_si(p.imu[0]);
  EXPECT_NEAR(si.gyro_rad_s, -69 * 0.09766 * std::numbers::pi / 180.0, 1e-12);
  EXPECT_NEAR(si.temperature_c, 68 * 0.1453 + 25.0, 1e-12);
  EXPECT_NEAR(si.accel_x_m_s2, 764 * 0.001221 * 9.80665, 1e-12);

  // Gravity: the six accelerometer axes see about 1 g in all (median over the capture).
  std::vector<double> g;
  std::uint32_t previous = 0;
  for (const auto& packet : packets) {
    ASSERT_EQ(hdl::parse_position_packet(packet.payload(), p), hdl::PositionPacketStatus::Ok);
    EXPECT_GT(p.timestamp_us, previous);
    previous = p.timestamp_us;
    double sum = 0;
    for (const auto& u : p.imu) {
      const auto r = hdl::to_si(u);
      sum += r.accel_x_m_s2 * r.accel_x_m_s2 + r.accel_y_m_s2 * r.accel_y_m_s2;
    }
    g.push_back(std::sqrt(sum / 2.0) / 9.80665);
    tnr::fw::nmea::Gprmc rmc;
    EXPECT_EQ(tnr::fw::nmea::parse_gprmc(p.sentence(), rmc), tnr::fw::nmea::Status::Ok) << p.sentence();
  }
  std::nth_element(g.begin(), g.begin() + static_cast<long>(g.size() / 2), g.end());
  EXPECT_NEAR(g[g.size() / 2], 0.968, 0.01);
}

TEST(Hdl32ePositionPacket, EncodeRoundTripsAndSizeIsChecked) {
  hdl::PositionPacket p;
  p.imu[0] = {-69, 68, 764, 4};
  p.imu[2] = {2047, -2048, -1, 0};
  p.timestamp_us = 123456789;
  p.pps_status = 2;
  const std::string_view nmea = "$GPRMC,214106,A,3707.8178,N,12139.2690,W,010.3,188.2,230715,013.8,E,D*05";
  std::copy(nmea.begin(), nmea.end(), p.nmea.begin());
  std::vector<std::uint8_t> bytes(hdl::kPositionPacketSize);
  hdl::encode_position_packet(p, std::span<std::uint8_t, hdl::kPositionPacketSize>(bytes.data(), bytes.size()));
  hdl::PositionPacket q;
  ASSERT_EQ(hdl::parse_position_packet(bytes, q), hdl::PositionPacketStatus::Ok);
  EXPECT_EQ(q.imu[0].gyro, -69);
  EXPECT_EQ(q.imu[2].gyro, 2047);
  EXPECT_EQ(q.imu[2].temperature, -2048);
  EXPECT_EQ(q.imu[2].accel_x, -1);
  EXPECT_EQ(q.timestamp_us, 123456789u);
  EXPECT_EQ(q.pps_status, 2);
  EXPECT_EQ(q.sentence(), nmea);
  EXPECT_EQ(hdl::parse_position_packet(std::span(bytes).first(511), q), hdl::PositionPacketStatus::WrongSize);
}

TEST(Hdl32ePositionPacket, AnUnterminatedSentenceIsBounded) {
  std::vector<std::uint8_t> bytes(hdl::kPositionPacketSize, 'A');
  hdl::PositionPacket q;
  ASSERT_EQ(hdl::parse_position_packet(bytes, q), hdl::PositionPacketStatus::Ok);
  EXPECT_EQ(q.sentence().size(), hdl::kNmeaMaxLength);
}
