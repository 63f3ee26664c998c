// TI/Puma frames: ids, fixed point, unit conversions, decode statuses, startup sequence.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>

#include "can_test_frames.hpp"
#include "tnr/firmware_iface/puma.hpp"

namespace can = tnr::fw::can;
namespace puma = tnr::fw::puma;
using puma::Id;

namespace {
using tnr::test::frame;
constexpr std::uint32_t api(std::uint32_t cls, std::uint32_t index) { return 0x02020000u | cls | (index << 6); }
}  // namespace

TEST(Puma, KnownVectorSpeedSet) {
  // docs/protocols.md 2.6: 02020482#F964F202 = device 2 SPD_SET 754.4 RPM.
  const can::Frame f = frame(0x80000000u | 0x02020482u, {0xF9, 0x64, 0xF2, 0x02});
  puma::Decoded d;
  ASSERT_EQ(puma::decode(f, d), puma::DecodeStatus::Ok);
  EXPECT_EQ(d.id, Id::SpeedSet);
  EXPECT_EQ(d.device, 2);
  EXPECT_DOUBLE_EQ(d.value, 0x02F264F9 / 65536.0);
  EXPECT_NEAR(d.value, 754.39, 0.01);
  // It is 1 rad/s at the wheel with the gear ratio 79: 60 x 79 / 2 pi = 754.394.
  EXPECT_NEAR(puma::motor_rpm_to_wheel_rad_s(d.value, 79.0), 1.0, 1e-6);
  const can::Frame e = puma::encode_speed_set(2, puma::wheel_rad_s_to_motor_rpm(1.0, 79.0));
  EXPECT_EQ(e.can_id, f.can_id);
  EXPECT_EQ(e.len, 4);
  EXPECT_EQ(e.data, f.data);
}

TEST(Puma, IdsFollowTheFormula) {
  // 0x02020000 | class | index << 6 | device (docs/protocols.md 2.2).
  EXPECT_EQ(static_cast<std::uint32_t>(Id::SpeedSet), api(0x400, 2));
  EXPECT_EQ(static_cast<std::uint32_t>(Id::SpeedP), api(0x400, 3));
  EXPECT_EQ(static_cast<std::uint32_t>(Id::SpeedRef), api(0x400, 6));
  EXPECT_EQ(static_cast<std::uint32_t>(Id::PositionRef), api(0xC00, 6));
  EXPECT_EQ(static_cast<std::uint32_t>(Id::StatusPosition), api(0x1400, 4));
  EXPECT_EQ(static_cast<std::uint32_t>(Id::StatusSpeed), api(0x1400, 5));
  EXPECT_EQ(static_cast<std::uint32_t>(Id::StatusFault), api(0x1400, 7));
  EXPECT_EQ(static_cast<std::uint32_t>(Id::StatusPower), api(0x1400, 8));
  EXPECT_EQ(static_cast<std::uint32_t>(Id::StatusControlMode), api(0x1400, 9));
  EXPECT_EQ(static_cast<std::uint32_t>(Id::ConfigEncoderLines), api(0x1C00, 1));
  EXPECT_EQ(puma::make_id(Id::StatusSpeed, 5), 0x02021545u);
  EXPECT_EQ(puma::make_id(Id::StatusSpeed, 0x45), 0x02021545u);  // device is 6 bits
}

TEST(Puma, FixedPoint16_16) {
  EXPECT_EQ(puma::to_16_16(1.5), 0x00018000);
  EXPECT_EQ(puma::to_16_16(-1.0), -65536);
  EXPECT_EQ(puma::to_16_16(1.0 / 65536.0 * 0.6), 1);  // rounds to nearest
  EXPECT_EQ(puma::to_16_16(1e9), std::numeric_limits<std::int32_t>::max());
  EXPECT_EQ(puma::to_16_16(-1e9), std::numeric_limits<std::int32_t>::min());
  EXPECT_EQ(puma::to_16_16(std::numeric_limits<double>::infinity()), std::numeric_limits<std::int32_t>::max());
  EXPECT_EQ(puma::to_16_16(std::numeric_limits<double>::quiet_NaN()), 0);
  EXPECT_DOUBLE_EQ(puma::from_16_16(0x00018000), 1.5);
  EXPECT_DOUBLE_EQ(puma::from_16_16(-98304), -1.5);
}

TEST(Puma, FixedPoint8_8) {
  EXPECT_EQ(puma::to_8_8(26.5), 6784);
  EXPECT_EQ(puma::to_8_8(-1.0), -256);
  EXPECT_EQ(puma::to_8_8(200.0), 32767);
  EXPECT_EQ(puma::to_8_8(-200.0), -32768);
  EXPECT_EQ(puma::to_8_8(std::numeric_limits<double>::quiet_NaN()), 0);
  EXPECT_DOUBLE_EQ(puma::from_8_8(6784), 26.5);
  EXPECT_DOUBLE_EQ(puma::from_8_8(-128), -0.5);
  const can::Frame f = puma::encode_8_8(Id::StatusBusVoltage, 3, 26.5);  // 0x1A80
  EXPECT_EQ(f.id(), 0x02021443u);
  EXPECT_EQ(f.len, 2);
  EXPECT_EQ(f.data[0], 0x80);
  EXPECT_EQ(f.data[1], 0x1A);
}

TEST(Puma, UnitConversions) {
  EXPECT_NEAR(puma::wheel_rad_s_to_motor_rpm(2.0 * std::numbers::pi, 24.0), 60.0 * 24.0, 1e-9);
  EXPECT_NEAR(puma::motor_rpm_to_wheel_rad_s(60.0 * 24.0, 24.0), 2.0 * std::numbers::pi, 1e-12);
  EXPECT_NEAR(puma::motor_rpm_to_wheel_rad_s(puma::wheel_rad_s_to_motor_rpm(-0.7, 79.0), 79.0), -0.7, 1e-12);
  EXPECT_NEAR(puma::motor_rev_to_wheel_rad(79.0, 79.0), 2.0 * std::numbers::pi, 1e-12);
  EXPECT_NEAR(puma::motor_rev_to_wheel_rad(-12.0, 24.0), -std::numbers::pi, 1e-12);
}

TEST(Puma, IntegerEncodings) {
  const can::Frame lines = puma::encode_u16(Id::ConfigEncoderLines, 4, 1024);
  EXPECT_EQ(lines.can_id, 0x80000000u | 0x02021C44u);
  EXPECT_EQ(lines.len, 2);
  EXPECT_EQ(lines.data[0], 0x00);
  EXPECT_EQ(lines.data[1], 0x04);
  const can::Frame power = puma::encode_u8(Id::StatusPower, 4, 1);
  EXPECT_EQ(power.id(), 0x02021604u);
  EXPECT_EQ(power.len, 1);
  EXPECT_EQ(power.data[0], 1);
  const can::Frame read = puma::encode_read_request(Id::StatusSpeed, 2);
  EXPECT_EQ(read.can_id, 0x82021542u);
  EXPECT_EQ(read.len, 0);
  EXPECT_FALSE(read.remote());  // a Puma read is a data frame with DLC 0, not an RTR
}

TEST(Puma, PayloadLengths) {
  EXPECT_EQ(puma::payload_length(Id::SpeedEnable), 0);
  EXPECT_EQ(puma::payload_length(Id::StatusFault), 1);
  EXPECT_EQ(puma::payload_length(Id::ConfigEncoderLines), 2);
  EXPECT_EQ(puma::payload_length(Id::StatusCurrent), 2);
  EXPECT_EQ(puma::payload_length(Id::StatusPosition), 4);
}

TEST(Puma, DecodeStatusesAndValues) {
  puma::Decoded d;
  ASSERT_EQ(puma::decode(puma::encode_read_request(Id::StatusPosition, 5), d), puma::DecodeStatus::ReadRequest);
  EXPECT_EQ(d.id, Id::StatusPosition);
  EXPECT_EQ(d.device, 5);

  ASSERT_EQ(puma::decode(puma::encode_16_16(Id::StatusPosition, 5, -12.25), d), puma::DecodeStatus::Ok);
  EXPECT_DOUBLE_EQ(d.value, -12.25);

  ASSERT_EQ(puma::decode(frame(0x80000000u | 0x020215C3u, {puma::kFaultTemperature | puma::kFaultComms}), d),
            puma::DecodeStatus::Ok);
  EXPECT_EQ(d.id, Id::StatusFault);
  EXPECT_EQ(d.device, 3);
  EXPECT_EQ(d.integer, 0x12u);

  ASSERT_EQ(puma::decode(puma::encode_u8(Id::StatusControlMode, 2, 2), d), puma::DecodeStatus::Ok);
  EXPECT_EQ(static_cast<puma::ControlMode>(d.integer), puma::ControlMode::Speed);

  ASSERT_EQ(puma::decode(puma::encode_u16(Id::ConfigEncoderLines, 2, 1024), d), puma::DecodeStatus::Ok);
  EXPECT_EQ(d.integer, 1024u);

  ASSERT_EQ(puma::decode(puma::encode_8_8(Id::StatusCurrent, 2, -3.5), d), puma::DecodeStatus::Ok);
  EXPECT_DOUBLE_EQ(d.value, -3.5);
}

TEST(Puma, WrongLength) {
  puma::Decoded d;
  EXPECT_EQ(puma::decode(frame(0x82020482u, {0xF9, 0x64}), d), puma::DecodeStatus::WrongLength);  // 16.16 needs 4
  EXPECT_EQ(d.id, Id::SpeedSet);
  EXPECT_EQ(d.device, 2);
  EXPECT_EQ(puma::decode(frame(0x82021602u, {1, 0}), d), puma::DecodeStatus::WrongLength);  // u8 needs 1
  EXPECT_EQ(puma::decode(frame(0x82021C42u, {0}), d), puma::DecodeStatus::WrongLength);     // u16 needs 2
  EXPECT_EQ(puma::decode(frame(0x82021442u, {0, 0, 0, 0}), d), puma::DecodeStatus::WrongLength);  // 8.8 needs 2
  EXPECT_EQ(puma::decode(frame(0x82020402u, {1}), d), puma::DecodeStatus::WrongLength);  // an enable has no data
}

TEST(Puma, NotPuma) {
  puma::Decoded d;
  EXPECT_EQ(puma::decode(frame(0x00000482u, {1, 2, 3, 4}), d), puma::DecodeStatus::NotPuma);  // standard id
  EXPECT_EQ(puma::decode(frame(0x80000000u | api(0x1400, 6) | 2u, {1, 2, 3, 4}), d),
            puma::DecodeStatus::NotPuma);  // STATUS_LIMIT: not a message this module speaks
  EXPECT_EQ(puma::decode(frame(0x803035E5u, {0, 0, 0x80, 0x3F}), d), puma::DecodeStatus::NotPuma);  // Lynx
  EXPECT_EQ(puma::decode(frame(0x82020480u | 0x01000000u, {1, 2, 3, 4}), d), puma::DecodeStatus::NotPuma);  // type 3
  can::Frame rtr = puma::encode_read_request(Id::StatusSpeed, 2);
  rtr.can_id |= can::kRtrFlag;
  EXPECT_EQ(puma::decode(rtr, d), puma::DecodeStatus::NotPuma);
  EXPECT_EQ(puma::decode(frame(0x20000040u, {0, 0, 0, 0, 0, 0, 0, 0}), d), puma::DecodeStatus::NotPuma);  // error frame
}

TEST(Puma, StartupSequenceOrderAndContent) {
  puma::StartupSettings s;
  s.encoder_lines = 1024;
  s.p = 0.5;
  s.i = 0.25;
  s.d = 0.0;
  const auto seq = puma::startup_sequence(3, s);
  ASSERT_EQ(seq.size(), 9u);
  const std::array<Id, 9> order = {Id::StatusPower, Id::PositionRef, Id::SpeedRef, Id::ConfigEncoderLines,
                                   Id::SpeedEnable, Id::SpeedEnable, Id::SpeedP, Id::SpeedI, Id::SpeedD};
  for (std::size_t k = 0; k < seq.size(); ++k) {
    EXPECT_TRUE(seq[k].extended()) << k;
    EXPECT_EQ(seq[k].id(), puma::make_id(order[k], 3)) << k;
  }
  puma::Decoded d;
  ASSERT_EQ(puma::decode(seq[0], d), puma::DecodeStatus::Ok);
  EXPECT_EQ(d.integer, 1u);  // clearing the power flag is a write of 1
  ASSERT_EQ(puma::decode(seq[1], d), puma::DecodeStatus::Ok);
  EXPECT_EQ(d.integer, puma::kRefEncoder);
  ASSERT_EQ(puma::decode(seq[2], d), puma::DecodeStatus::Ok);
  EXPECT_EQ(d.integer, puma::kRefQuadEncoder);
  ASSERT_EQ(puma::decode(seq[3], d), puma::DecodeStatus::Ok);
  EXPECT_EQ(d.integer, 1024u);
  EXPECT_EQ(seq[4].len, 0);
  EXPECT_EQ(seq[5].len, 0);
  ASSERT_EQ(puma::decode(seq[6], d), puma::DecodeStatus::Ok);
  EXPECT_DOUBLE_EQ(d.value, 0.5);
  ASSERT_EQ(puma::decode(seq[7], d), puma::DecodeStatus::Ok);
  EXPECT_DOUBLE_EQ(d.value, 0.25);
  ASSERT_EQ(puma::decode(seq[8], d), puma::DecodeStatus::Ok);
  EXPECT_DOUBLE_EQ(d.value, 0.0);
}
