// can::Frame layout, make_extended, the float32 byte order, and SocketCAN error frames.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <limits>

#include "tnr/firmware_iface/can_error.hpp"
#include "tnr/firmware_iface/can_frame.hpp"

namespace can = tnr::fw::can;

TEST(CanFrame, LayoutMatchesStructCanFrame) {
  // linux/can.h: can_id @0, len @4, __pad @5, __res0 @6, len8_dlc @7, data @8, 8-aligned.
  EXPECT_EQ(sizeof(can::Frame), 16u);
  EXPECT_EQ(alignof(can::Frame), 8u);
  EXPECT_EQ(offsetof(can::Frame, can_id), 0u);
  EXPECT_EQ(offsetof(can::Frame, len), 4u);
  EXPECT_EQ(offsetof(can::Frame, len8_dlc), 7u);
  EXPECT_EQ(offsetof(can::Frame, data), 8u);
}

TEST(CanFrame, MakeExtendedSetsEffFlagIdAndPayload) {
  const std::array<std::uint8_t, 3> b{0x11, 0x22, 0x33};
  const can::Frame f = can::make_extended(0x003035E5, b);
  EXPECT_EQ(f.can_id, 0x803035E5u);
  EXPECT_TRUE(f.extended());
  EXPECT_FALSE(f.remote());
  EXPECT_FALSE(f.error());
  EXPECT_EQ(f.id(), 0x003035E5u);
  EXPECT_EQ(f.len, 3);
  EXPECT_EQ(f.data[0], 0x11);
  EXPECT_EQ(f.data[2], 0x33);
  EXPECT_EQ(f.data[3], 0x00);
  EXPECT_EQ(f.payload().size(), 3u);
}

TEST(CanFrame, MakeExtendedMasksTheIdTo29BitsAndTruncatesPayload) {
  std::array<std::uint8_t, 10> b{};
  for (std::size_t i = 0; i < b.size(); ++i) b[i] = static_cast<std::uint8_t>(i + 1);
  const can::Frame f = can::make_extended(0xFFFFFFFFu, b);
  EXPECT_EQ(f.can_id, can::kEffFlag | can::kEffMask);  // no RTR/ERR leak from the id
  EXPECT_FALSE(f.remote());
  EXPECT_FALSE(f.error());
  EXPECT_EQ(f.len, 8);
  EXPECT_EQ(f.data[7], 8);
}

TEST(CanFrame, StandardIdUsesTheElevenBitMask) {
  can::Frame f;
  f.can_id = 0x1234567u;  // no EFF flag
  EXPECT_EQ(f.id(), 0x567u);
  f.len = 15;  // raw DLC beyond 8 never reads past data[]
  EXPECT_EQ(f.payload().size(), 8u);
}

TEST(CanFrame, Float32IsLittleEndianIeee754) {
  std::array<std::uint8_t, 4> b{};
  can::store_f32(b.data(), 1.0f);  // 0x3F800000
  EXPECT_EQ(b, (std::array<std::uint8_t, 4>{0x00, 0x00, 0x80, 0x3F}));
  can::store_f32(b.data(), -2.5f);  // 0xC0200000
  EXPECT_EQ(b, (std::array<std::uint8_t, 4>{0x00, 0x00, 0x20, 0xC0}));
  const std::array<std::uint8_t, 4> pi{0xDB, 0x0F, 0x49, 0x40};  // 0x40490FDB
  EXPECT_FLOAT_EQ(can::load_f32(pi.data()), 3.14159265f);
}

TEST(CanFrame, Float32RoundTripsUnalignedAndSpecialValues) {
  std::array<std::uint8_t, 7> buf{};
  for (float v : {0.0f, -0.0f, 1e-38f, 123.456f, std::numeric_limits<float>::max(),
                  std::numeric_limits<float>::infinity()}) {
    can::store_f32(buf.data() + 1, v);  // odd offset: the Lynx value sits at data[1]
    const float back = can::load_f32(buf.data() + 1);
    EXPECT_EQ(std::memcmp(&back, &v, 4), 0) << v;
  }
  can::store_f32(buf.data() + 1, std::numeric_limits<float>::quiet_NaN());
  EXPECT_TRUE(std::isnan(can::load_f32(buf.data() + 1)));
}

// ---- SocketCAN error frames (linux/can/error.h) ----

TEST(CanError, NonErrorFrameIsRejected) {
  can::BusError e;
  e.bus_off = true;
  const can::Frame f = can::make_extended(0x123, {});
  EXPECT_FALSE(can::decode_error_frame(f, e));
}

TEST(CanError, BusOffFromKernelBytes) {
  // As candump shows it: 20000040#0000000000000000.
  can::Frame f;
  f.can_id = 0x20000040u;
  f.len = 8;
  can::BusError e;
  ASSERT_TRUE(can::decode_error_frame(f, e));
  EXPECT_TRUE(e.bus_off);
  EXPECT_FALSE(e.restarted);
  EXPECT_FALSE(e.error_passive);
  EXPECT_FALSE(e.no_ack);
}

TEST(CanError, ControllerPassiveWithCounters) {
  // 20000204#0020000000008000: CRTL | CNT, data[1] = TX passive, tx 128, rx 0.
  can::Frame f;
  f.can_id = 0x20000204u;
  f.len = 8;
  f.data = {0x00, 0x20, 0x00, 0x00, 0x00, 0x00, 0x80, 0x05};
  can::BusError e;
  ASSERT_TRUE(can::decode_error_frame(f, e));
  EXPECT_TRUE(e.error_passive);
  EXPECT_FALSE(e.error_warning);
  EXPECT_FALSE(e.bus_off);
  EXPECT_EQ(e.tx_errors, 128);
  EXPECT_EQ(e.rx_errors, 5);
}

TEST(CanError, ControllerStateBitsNeedTheControllerClass) {
  can::Frame f;
  f.can_id = can::kErrFlag | can::kErrProtocol;  // data[1] means something else here
  f.len = 8;
  f.data[1] = can::kCtrlRxWarn | can::kCtrlTxPassive;
  f.data[6] = 99;
  can::BusError e;
  ASSERT_TRUE(can::decode_error_frame(f, e));
  EXPECT_TRUE(e.protocol);
  EXPECT_FALSE(e.error_warning);
  EXPECT_FALSE(e.error_passive);
  EXPECT_EQ(e.tx_errors, 0);  // no kErrCounters: data[6] is not a counter
}

TEST(CanError, WarningActiveRestartedNoAck) {
  can::BusError e;
  ASSERT_TRUE(can::decode_error_frame(can::make_error_frame(can::kErrController, can::kCtrlRxWarn), e));
  EXPECT_TRUE(e.error_warning);
  EXPECT_FALSE(e.back_to_active);
  ASSERT_TRUE(can::decode_error_frame(can::make_error_frame(can::kErrController, can::kCtrlActive), e));
  EXPECT_TRUE(e.back_to_active);
  EXPECT_FALSE(e.error_warning);  // decode resets the previous result
  ASSERT_TRUE(can::decode_error_frame(can::make_error_frame(can::kErrRestarted), e));
  EXPECT_TRUE(e.restarted);
  ASSERT_TRUE(can::decode_error_frame(can::make_error_frame(can::kErrNoAck), e));
  EXPECT_TRUE(e.no_ack);
  EXPECT_FALSE(e.restarted);
}

TEST(CanError, MakeErrorFrameMatchesTheKernelShape) {
  const can::Frame f = can::make_error_frame(can::kErrBusOff);
  EXPECT_EQ(f.can_id, 0x20000040u);
  EXPECT_EQ(f.len, 8);
  EXPECT_EQ(f.data, (std::array<std::uint8_t, 8>{}));
  const can::Frame c = can::make_error_frame(0, can::kCtrlTxPassive);  // controller bits imply CRTL
  EXPECT_EQ(c.can_id, 0x20000004u);
  EXPECT_EQ(c.data[1], 0x20);
}
