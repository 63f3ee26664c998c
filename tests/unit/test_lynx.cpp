// Lynx (Husky A300) frames: ids, DLCs, byte vectors, decode statuses, direction convention.
#include <gtest/gtest.h>

#include <array>
#include <cmath>

#include "can_test_frames.hpp"
#include "tnr/firmware_iface/lynx.hpp"

namespace can = tnr::fw::can;
namespace lynx = tnr::fw::lynx;
using lynx::DecodeStatus;
using lynx::Message;

namespace {
using tnr::test::frame;
}  // namespace

TEST(Lynx, VelocityDemandKnownVector) {
  // docs/protocols.md 2.3: VELOCITY_DEMAND to node 101 has id 0x003035E5.
  EXPECT_EQ(lynx::make_id(Message::VelocityDemand, 101), 0x003035E5u);
  const can::Frame f = lynx::encode_velocity_demand(101, 1.0f);
  EXPECT_EQ(f.can_id, 0x803035E5u);
  EXPECT_EQ(f.len, 4);
  EXPECT_EQ(f.data, (std::array<std::uint8_t, 8>{0x00, 0x00, 0x80, 0x3F, 0, 0, 0, 0}));
}

TEST(Lynx, IdsOfEveryMessage) {
  EXPECT_EQ(lynx::make_id(Message::Feedback, 102), (0x7000u << 7) | 102u);
  EXPECT_EQ(lynx::make_id(Message::Feedback, 102), 0x00380066u);
  EXPECT_EQ(lynx::make_id(Message::Status, 104), 0x003800E8u);
  EXPECT_EQ(lynx::make_id(Message::Debug, 103), 0x00380167u);
  EXPECT_EQ(lynx::make_id(Message::SystemProtection, 101), 0x00600065u);
  EXPECT_EQ(lynx::make_id(Message::MotorProtection, 101), 0x006000E5u);
  EXPECT_EQ(lynx::make_id(Message::Feedback, 0xFF), lynx::make_id(Message::Feedback, 0x7F));  // node is 7 bits
}

TEST(Lynx, FeedbackBytes) {
  const can::Frame f = lynx::encode_feedback(102, lynx::FeedbackIndex::Velocity, -3.5f);  // 0xC0600000
  EXPECT_EQ(f.can_id, 0x80380066u);
  EXPECT_EQ(f.len, 5);
  EXPECT_EQ(f.data, (std::array<std::uint8_t, 8>{0x02, 0x00, 0x00, 0x60, 0xC0, 0, 0, 0}));
}

TEST(Lynx, StatusIntegerAndFloatBytes) {
  const can::Frame s = lynx::encode_status_integer(104, lynx::StatusIndex::StatusFlags, lynx::kStatusFlagEstop);
  EXPECT_EQ(s.can_id, 0x803800E8u);
  EXPECT_EQ(s.len, 5);
  EXPECT_EQ(s.data, (std::array<std::uint8_t, 8>{0x04, 0x10, 0x00, 0x00, 0x00, 0, 0, 0}));
  const can::Frame t = lynx::encode_status_float(104, lynx::StatusIndex::MotorTemperature, 2.0f);  // 0x40000000
  EXPECT_EQ(t.data, (std::array<std::uint8_t, 8>{0x01, 0x00, 0x00, 0x00, 0x40, 0, 0, 0}));
}

TEST(Lynx, ProtectionFramesAreOneByte) {
  const can::Frame s = lynx::encode_system_protection(103, lynx::ProtectionState::Throttled);
  EXPECT_EQ(s.can_id, 0x80600067u);
  EXPECT_EQ(s.len, 1);
  EXPECT_EQ(s.data[0], 2);
  const can::Frame m = lynx::encode_motor_protection(103, 4);
  EXPECT_EQ(m.id(), 0x006000E7u);
  EXPECT_EQ(m.len, 1);
  EXPECT_EQ(m.data[0], 4);
}

TEST(Lynx, DecodeRoundTripsEveryMessage) {
  lynx::Decoded d;
  ASSERT_EQ(lynx::decode(lynx::encode_velocity_demand(104, -0.25f), d), DecodeStatus::Ok);
  EXPECT_EQ(d.message, Message::VelocityDemand);
  EXPECT_EQ(d.node, 104);
  EXPECT_FLOAT_EQ(d.value, -0.25f);

  ASSERT_EQ(lynx::decode(lynx::encode_feedback(101, lynx::FeedbackIndex::Travel, 12.75f), d), DecodeStatus::Ok);
  EXPECT_EQ(d.message, Message::Feedback);
  EXPECT_EQ(d.node, 101);
  EXPECT_EQ(d.index, 3);
  EXPECT_FLOAT_EQ(d.value, 12.75f);

  ASSERT_EQ(lynx::decode(lynx::encode_status_integer(102, lynx::StatusIndex::ErrorFlags, 0xDEADBEEF), d), DecodeStatus::Ok);
  EXPECT_EQ(d.message, Message::Status);
  EXPECT_EQ(d.index, 6);
  EXPECT_EQ(d.integer, 0xDEADBEEFu);

  ASSERT_EQ(lynx::decode(lynx::encode_status_float(102, lynx::StatusIndex::PcbTemperature, 41.5f), d), DecodeStatus::Ok);
  EXPECT_EQ(d.index, 3);
  EXPECT_FLOAT_EQ(d.value, 41.5f);
  EXPECT_EQ(d.integer, 0u);

  ASSERT_EQ(lynx::decode(lynx::encode_system_protection(101, lynx::ProtectionState::Off), d), DecodeStatus::Ok);
  EXPECT_EQ(d.message, Message::SystemProtection);
  EXPECT_EQ(d.integer, 4u);

  ASSERT_EQ(lynx::decode(lynx::encode_motor_protection(101, 1), d), DecodeStatus::Ok);
  EXPECT_EQ(d.message, Message::MotorProtection);
  EXPECT_EQ(d.integer, 1u);
}

TEST(Lynx, DecodeKnownStatusBytes) {
  // 0x803800E5 [00][00 01 00 01]: node 101 firmware version 0x01000100 (1.0.1 release).
  lynx::Decoded d;
  ASSERT_EQ(lynx::decode(frame(0x803800E5u, {0x00, 0x00, 0x01, 0x00, 0x01}), d), DecodeStatus::Ok);
  EXPECT_EQ(d.message, Message::Status);
  EXPECT_EQ(d.node, 101);
  EXPECT_EQ(d.index, 0);
  EXPECT_EQ(d.integer, 0x01000100u);
}

TEST(Lynx, DebugFramesDecodeRaw) {
  lynx::Decoded d;
  ASSERT_EQ(lynx::decode(frame(0x80000000u | lynx::make_id(Message::Debug, 103), {9, 0x00, 0x00, 0x80, 0x3F}), d),
            DecodeStatus::Ok);
  EXPECT_EQ(d.message, Message::Debug);
  EXPECT_EQ(d.index, 9);
  EXPECT_EQ(d.integer, 0x3F800000u);
  EXPECT_FLOAT_EQ(d.value, 1.0f);
}

TEST(Lynx, NotLynxFrames) {
  lynx::Decoded d;
  can::Frame std_frame = lynx::encode_velocity_demand(101, 1.0f);
  std_frame.can_id = 0x065;  // standard id
  EXPECT_EQ(lynx::decode(std_frame, d), DecodeStatus::NotLynx);
  can::Frame rtr = lynx::encode_velocity_demand(101, 1.0f);
  rtr.can_id |= can::kRtrFlag;
  EXPECT_EQ(lynx::decode(rtr, d), DecodeStatus::NotLynx);
  can::Frame err = lynx::encode_velocity_demand(101, 1.0f);
  err.can_id |= can::kErrFlag;
  EXPECT_EQ(lynx::decode(err, d), DecodeStatus::NotLynx);
  // A Puma id (02020482#F964F202) and Lynx ids this module does not speak (gains 0x9000).
  EXPECT_EQ(lynx::decode(frame(0x82020482u, {0xF9, 0x64, 0xF2, 0x02}), d), DecodeStatus::NotLynx);
  EXPECT_EQ(lynx::decode(frame(0x80000000u | (0x9000u << 7) | 101u, {1, 2, 3, 4}), d), DecodeStatus::NotLynx);
  EXPECT_EQ(lynx::decode(frame(0x80000000u | (0x606Au << 7) | 101u, {1, 2, 3, 4}), d), DecodeStatus::NotLynx);
}

TEST(Lynx, WrongLengthKeepsMessageAndNode) {
  lynx::Decoded d;
  EXPECT_EQ(lynx::decode(frame(0x803035E5u, {0, 0, 0x80, 0x3F, 0}), d), DecodeStatus::WrongLength);
  EXPECT_EQ(d.message, Message::VelocityDemand);
  EXPECT_EQ(d.node, 101);
  EXPECT_EQ(lynx::decode(frame(0x80380066u, {2, 0, 0, 0}), d), DecodeStatus::WrongLength);
  EXPECT_EQ(d.message, Message::Feedback);
  EXPECT_EQ(d.node, 102);
  EXPECT_EQ(lynx::decode(frame(0x80380066u, {}), d), DecodeStatus::WrongLength);  // a request, not data
  EXPECT_EQ(lynx::decode(frame(0x80600065u, {0, 0}), d), DecodeStatus::WrongLength);
  EXPECT_EQ(lynx::decode(frame(0x806000E5u, {}), d), DecodeStatus::WrongLength);
}

TEST(Lynx, UnknownIndex) {
  lynx::Decoded d;
  EXPECT_EQ(lynx::decode(frame(0x80380066u, {4, 0, 0, 0, 0}), d), DecodeStatus::UnknownIndex);
  EXPECT_EQ(d.node, 102);
  EXPECT_EQ(d.index, 4);
  EXPECT_EQ(lynx::decode(frame(0x803800E8u, {7, 0, 0, 0, 0}), d), DecodeStatus::UnknownIndex);
  EXPECT_EQ(lynx::decode(frame(0x803800E8u, {0xFF, 0, 0, 0, 0}), d), DecodeStatus::UnknownIndex);
  EXPECT_EQ(lynx::decode(frame(0x803800E8u, {6, 0, 0, 0, 0}), d), DecodeStatus::Ok);
}

TEST(Lynx, StatusIndexTypes) {
  using lynx::StatusIndex;
  EXPECT_TRUE(lynx::status_is_integer(StatusIndex::Version));
  EXPECT_FALSE(lynx::status_is_integer(StatusIndex::MotorTemperature));
  EXPECT_FALSE(lynx::status_is_integer(StatusIndex::McuTemperature));
  EXPECT_FALSE(lynx::status_is_integer(StatusIndex::PcbTemperature));
  EXPECT_TRUE(lynx::status_is_integer(StatusIndex::StatusFlags));
  EXPECT_TRUE(lynx::status_is_integer(StatusIndex::WarningFlags));
  EXPECT_TRUE(lynx::status_is_integer(StatusIndex::ErrorFlags));
}

TEST(Lynx, A300NodesAndDirections) {
  // clearpath_robot config/a300.yaml: RL 101, FL 102, FR 103, RR 104; directions 1 1 -1 -1.
  ASSERT_EQ(lynx::kA300Nodes.size(), 4u);
  EXPECT_EQ(lynx::kA300Nodes[0].id, 101);
  EXPECT_EQ(lynx::kA300Nodes[3].id, 104);
  EXPECT_EQ(lynx::kA300Nodes[0].direction, +1);
  EXPECT_EQ(lynx::kA300Nodes[1].direction, +1);
  EXPECT_EQ(lynx::kA300Nodes[2].direction, -1);
  EXPECT_EQ(lynx::kA300Nodes[3].direction, -1);
  // Driving forward at 2 rad/s: the right-side nodes receive -2 (value = forward x direction).
  const auto fr = lynx::kA300Nodes[2];
  lynx::Decoded d;
  ASSERT_EQ(lynx::decode(lynx::encode_velocity_demand(fr.id, static_cast<float>(2.0 * fr.direction)), d),
            DecodeStatus::Ok);
  EXPECT_FLOAT_EQ(d.value, -2.0f);
  EXPECT_FLOAT_EQ(d.value * static_cast<float>(fr.direction), 2.0f);
}

TEST(Lynx, StatusFlagBits) {
  EXPECT_EQ(lynx::kStatusFlagEstop, 0x10u);  // STATUS_FLAG_ESTOPPED = 4 is a bit number
  EXPECT_EQ(lynx::kStatusFlagAdcCalibrated, 0x01u);
  EXPECT_EQ(lynx::kStatusFlagFocEnabled, 0x02u);
}
