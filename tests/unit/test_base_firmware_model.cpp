// The base firmware model on a fake clock: dynamics, stream rates, the controller-side
// timeout, direction signs, Puma reads and startup, each fault injection, no allocation.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>

#include "alloc_counter.hpp"
#include "tnr/firmware_iface/base_firmware_model.hpp"
#include "tnr/firmware_iface/can_error.hpp"

namespace can = tnr::fw::can;
namespace lynx = tnr::fw::lynx;
namespace puma = tnr::fw::puma;
using tnr::fw::BaseFirmwareModel;
using tnr::fw::BaseModelConfig;
using tnr::fw::BaseProtocol;

namespace {

constexpr double kDt = 0.001;  // fake-clock step

// What the host saw, per node (wheel order RL FL FR RR), from the frames the model sent.
struct Seen {
  std::array<std::array<int, 4>, 4> feedback{};  // [wheel][index]
  std::array<std::array<int, 7>, 4> status{};    // [wheel][index]
  std::array<float, 4> velocity{}, travel{};
  std::array<std::uint32_t, 4> status_flags{}, error_flags{};
  int error_frames = 0, other = 0;
  can::BusError last_bus_error;
  int total() const {
    int n = error_frames + other;
    for (const auto& w : feedback) for (int c : w) n += c;
    for (const auto& w : status) for (int c : w) n += c;
    return n;
  }
};

int wheel_of_node(std::uint8_t node) {
  for (int i = 0; i < 4; ++i) {
    if (lynx::kA300Nodes[static_cast<std::size_t>(i)].id == node) return i;
  }
  return -1;
}

void drain(BaseFirmwareModel& m, Seen& s) {
  can::Frame f;
  while (m.pop(f)) {
    if (can::decode_error_frame(f, s.last_bus_error)) {
      ++s.error_frames;
      continue;
    }
    lynx::Decoded d;
    if (lynx::decode(f, d) != lynx::DecodeStatus::Ok || wheel_of_node(d.node) < 0) {
      ++s.other;
      continue;
    }
    const auto w = static_cast<std::size_t>(wheel_of_node(d.node));
    if (d.message == lynx::Message::Feedback) {
      ++s.feedback[w][d.index];
      if (d.index == static_cast<std::uint8_t>(lynx::FeedbackIndex::Velocity)) s.velocity[w] = d.value;
      if (d.index == static_cast<std::uint8_t>(lynx::FeedbackIndex::Travel)) s.travel[w] = d.value;
    } else if (d.message == lynx::Message::Status) {
      ++s.status[w][d.index];
      if (d.index == static_cast<std::uint8_t>(lynx::StatusIndex::StatusFlags)) s.status_flags[w] = d.integer;
      if (d.index == static_cast<std::uint8_t>(lynx::StatusIndex::ErrorFlags)) s.error_flags[w] = d.integer;
    } else {
      ++s.other;
    }
  }
}

// Runs the model from t0 to t1 in 1 ms steps, popping as it goes; `demand` (forward rad/s,
// per wheel) is sent to every node every 20 ms when `send` is true.
void run(BaseFirmwareModel& m, Seen& s, double t0, double t1, const std::array<double, 4>& demand = {},
         bool send = false) {
  const int steps = static_cast<int>(std::lround((t1 - t0) / kDt));
  for (int k = 0; k <= steps; ++k) {
    const double t = t0 + k * kDt;
    if (send && k % 20 == 0) {
      for (std::size_t w = 0; w < 4; ++w) {
        const auto node = lynx::kA300Nodes[w];
        m.receive(lynx::encode_velocity_demand(node.id, static_cast<float>(demand[w] * node.direction)), t);
      }
    }
    m.advance(t);
    drain(m, s);
  }
}

BaseModelConfig puma_config() {
  BaseModelConfig c;
  c.protocol = BaseProtocol::Puma;
  c.gear_ratio = 79.0;
  return c;
}

// One Puma read: send the DLC-0 request, return the decoded reply (or false if none).
bool read(BaseFirmwareModel& m, puma::Id id, std::uint8_t dev, double t, puma::Decoded& out) {
  m.receive(puma::encode_read_request(id, dev), t);
  can::Frame f;
  bool got = false;
  while (m.pop(f)) {
    puma::Decoded d;
    if (puma::decode(f, d) == puma::DecodeStatus::Ok && d.id == id && d.device == dev) {
      out = d;
      got = true;
    }
  }
  return got;
}

}  // namespace

TEST(BaseFirmwareModel, StepReaches63PercentInOneTimeConstant) {
  BaseModelConfig c;
  c.wheel_time_constant_s = 0.08;
  BaseFirmwareModel m(c);
  m.advance(0.0);
  m.receive(lynx::encode_velocity_demand(101, 1.0f), 0.0);
  m.advance(0.08);
  const double expected = 1.0 - std::exp(-1.0);
  EXPECT_NEAR(m.wheel_speed(0), expected, 1e-12);
  // Travel is the exact integral: t - tau (1 - e^-t/tau) = tau e^-1 at t = tau.
  EXPECT_NEAR(m.wheel_travel(0), 0.08 * std::exp(-1.0), 1e-12);
  EXPECT_DOUBLE_EQ(m.wheel_speed(1), 0.0);
  // The feedback sent at t = 0.08 (the 4th 20 ms instant) says the same.
  Seen s;
  drain(m, s);
  EXPECT_EQ(s.feedback[0][2], 4);
  EXPECT_NEAR(s.velocity[0], expected, 1e-6);
  EXPECT_NEAR(s.travel[0], 0.08 * std::exp(-1.0), 1e-6);
}

TEST(BaseFirmwareModel, TravelIsExactWhateverTheStepSize) {
  BaseFirmwareModel coarse{BaseModelConfig{}}, fine{BaseModelConfig{}};
  for (auto* m : {&coarse, &fine}) {
    m->advance(0.0);
    m->receive(lynx::encode_velocity_demand(102, 3.0f), 0.0);
  }
  coarse.advance(0.3);
  for (int k = 1; k <= 3000; ++k) fine.advance(k * 0.0001);
  EXPECT_NEAR(coarse.wheel_travel(1), fine.wheel_travel(1), 1e-12);
  EXPECT_NEAR(coarse.wheel_speed(1), fine.wheel_speed(1), 1e-12);
  const double tau = 0.08;
  EXPECT_NEAR(coarse.wheel_travel(1), 3.0 * (0.3 - tau * (1.0 - std::exp(-0.3 / tau))), 1e-12);
}

TEST(BaseFirmwareModel, SaturatesAtMaxWheelSpeed) {
  BaseModelConfig c;
  c.max_wheel_rad_s = 5.0;
  BaseFirmwareModel m(c);
  Seen s;
  run(m, s, 0.0, 1.0, {50.0, -50.0, 0.0, 0.0}, true);
  // 1 s = 12.5 time constants toward the 5 rad/s limit, never past it.
  EXPECT_NEAR(m.wheel_speed(0), 5.0 * (1.0 - std::exp(-12.5)), 1e-9);
  EXPECT_NEAR(m.wheel_speed(1), -5.0 * (1.0 - std::exp(-12.5)), 1e-9);
  EXPECT_DOUBLE_EQ(m.demand(0), 50.0);  // the demand is what the host asked for
  EXPECT_LT(m.wheel_speed(0), 5.0);
}

TEST(BaseFirmwareModel, FeedbackAt50HzAndStatusAt20Hz) {
  BaseFirmwareModel m{BaseModelConfig{}};
  Seen s;
  run(m, s, 0.0, 2.005);  // instants at 0.02 k and 0.05 k in (0, 2.005]
  for (std::size_t w = 0; w < 4; ++w) {
    for (int i = 0; i < 4; ++i) EXPECT_EQ(s.feedback[w][static_cast<std::size_t>(i)], 100) << w << " " << i;
    for (int i = 0; i < 7; ++i) EXPECT_EQ(s.status[w][static_cast<std::size_t>(i)], 40) << w << " " << i;
  }
  EXPECT_EQ(s.other, 0);
  EXPECT_EQ(s.error_frames, 0);
  EXPECT_EQ(m.frames_dropped(), 0u);
  EXPECT_EQ(s.status_flags[0], lynx::kStatusFlagAdcCalibrated | lynx::kStatusFlagFocEnabled);
}

TEST(BaseFirmwareModel, ControllerTimeoutStopsTheWheel) {
  BaseModelConfig c;
  c.command_timeout_s = 0.5;
  BaseFirmwareModel m(c);
  m.advance(0.0);
  m.receive(lynx::encode_velocity_demand(101, 2.0f), 0.0);
  m.advance(0.49);
  EXPECT_DOUBLE_EQ(m.demand(0), 2.0);
  EXPECT_NEAR(m.wheel_speed(0), 2.0, 1e-2);
  m.advance(0.51);
  EXPECT_DOUBLE_EQ(m.demand(0), 0.0);
  m.advance(1.5);
  EXPECT_LT(std::fabs(m.wheel_speed(0)), 1e-4);
  // The timeout instant is integrated exactly: travel = 2 (0.5 - tau(1-e^-0.5/tau)) + decay.
  const double tau = 0.08;
  const double s_at = 2.0 * (1.0 - std::exp(-0.5 / tau));
  const double travel = 2.0 * (0.5 - tau * (1.0 - std::exp(-0.5 / tau))) + s_at * tau * (1.0 - std::exp(-1.0 / tau));
  EXPECT_NEAR(m.wheel_travel(0), travel, 1e-12);
}

TEST(BaseFirmwareModel, RegularDemandsKeepTheWheelRunning) {
  BaseFirmwareModel m{BaseModelConfig{}};
  Seen s;
  run(m, s, 0.0, 2.0, {1.5, 1.5, 1.5, 1.5}, true);
  for (std::size_t w = 0; w < 4; ++w) EXPECT_NEAR(m.wheel_speed(w), 1.5, 1e-6) << w;
}

TEST(BaseFirmwareModel, DirectionSigns) {
  BaseFirmwareModel m{BaseModelConfig{}};
  m.advance(0.0);
  // The same raw value +1 to every node: the right side (directions -1) turns backwards.
  for (const auto& node : lynx::kA300Nodes) m.receive(lynx::encode_velocity_demand(node.id, 1.0f), 0.0);
  EXPECT_DOUBLE_EQ(m.demand(0), 1.0);
  EXPECT_DOUBLE_EQ(m.demand(1), 1.0);
  EXPECT_DOUBLE_EQ(m.demand(2), -1.0);
  EXPECT_DOUBLE_EQ(m.demand(3), -1.0);

  // Forward on every wheel: feedback values come back in each node's sense.
  BaseFirmwareModel f{BaseModelConfig{}};
  Seen s;
  run(f, s, 0.0, 1.0, {2.0, 2.0, 2.0, 2.0}, true);
  for (std::size_t w = 0; w < 4; ++w) {
    const int dir = lynx::kA300Nodes[w].direction;
    EXPECT_GT(f.wheel_travel(w), 1.5) << w;  // forward truth is positive on all four
    EXPECT_NEAR(s.velocity[w], 2.0 * dir, 1e-3) << w;
    EXPECT_GT(s.travel[w] * static_cast<float>(dir), 1.5f) << w;
  }
}

TEST(BaseFirmwareModel, SilentNodeSendsNothingButStillDrives) {
  BaseFirmwareModel m{BaseModelConfig{}};
  m.set_silent(2, true);
  Seen s;
  run(m, s, 0.0, 1.0, {1.0, 1.0, 1.0, 1.0}, true);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(s.feedback[2][static_cast<std::size_t>(i)], 0);
  for (int i = 0; i < 7; ++i) EXPECT_EQ(s.status[2][static_cast<std::size_t>(i)], 0);
  EXPECT_EQ(s.feedback[1][2], 50);
  EXPECT_NEAR(m.wheel_speed(2), 1.0, 1e-4);  // it obeys; only the host is blind
  m.set_silent(2, false);
  Seen after;
  run(m, after, 1.001, 1.1);
  EXPECT_GT(after.feedback[2][2], 0);
}

TEST(BaseFirmwareModel, ErrorFlagsAreReportedAndStopTheWheel) {
  BaseFirmwareModel m{BaseModelConfig{}};
  Seen s;
  run(m, s, 0.0, 0.5, {1.0, 1.0, 1.0, 1.0}, true);
  EXPECT_EQ(s.error_flags[1], 0u);
  m.set_error_flags(1, 0x24);
  Seen e;
  run(m, e, 0.501, 1.5, {1.0, 1.0, 1.0, 1.0}, true);
  EXPECT_EQ(e.error_flags[1], 0x24u);
  EXPECT_EQ(e.error_flags[0], 0u);
  EXPECT_LT(std::fabs(m.wheel_speed(1)), 1e-4);
  EXPECT_NEAR(m.wheel_speed(0), 1.0, 1e-4);
}

TEST(BaseFirmwareModel, EstopStopsWheelsAndIsReported) {
  BaseFirmwareModel m{BaseModelConfig{}};
  Seen s;
  run(m, s, 0.0, 0.5, {1.0, 1.0, 1.0, 1.0}, true);
  EXPECT_EQ(s.status_flags[0] & lynx::kStatusFlagEstop, 0u);
  m.set_estop(true);
  Seen e;
  run(m, e, 0.501, 1.5, {1.0, 1.0, 1.0, 1.0}, true);  // the host keeps demanding
  for (std::size_t w = 0; w < 4; ++w) {
    EXPECT_NE(e.status_flags[w] & lynx::kStatusFlagEstop, 0u) << w;
    EXPECT_LT(std::fabs(m.wheel_speed(w)), 1e-4) << w;
    EXPECT_DOUBLE_EQ(m.demand(w), 0.0) << w;
  }
  m.set_estop(false);
  Seen r;
  run(m, r, 1.501, 1.7);  // no new demand: released, but it does not restart by itself
  EXPECT_EQ(r.status_flags[0] & lynx::kStatusFlagEstop, 0u);
  EXPECT_DOUBLE_EQ(m.demand(0), 0.0);
  EXPECT_LT(std::fabs(m.wheel_speed(0)), 1e-5);
}

TEST(BaseFirmwareModel, BusOffSilencesTheBusAndReportsErrorFrames) {
  BaseFirmwareModel m{BaseModelConfig{}};
  Seen s;
  run(m, s, 0.0, 0.2, {1.0, 1.0, 1.0, 1.0}, true);
  m.set_bus_off(true);
  Seen off;
  run(m, off, 0.201, 0.4, {3.0, 3.0, 3.0, 3.0}, true);
  EXPECT_EQ(off.error_frames, 1);
  EXPECT_TRUE(off.last_bus_error.bus_off);
  EXPECT_EQ(off.total(), 1);                 // nothing but the error frame
  EXPECT_DOUBLE_EQ(m.demand(0), 1.0);        // demands sent during bus-off never arrived
  m.set_bus_off(true);                       // no second error frame for the same state
  run(m, off, 0.401, 1.0);
  EXPECT_EQ(off.error_frames, 1);
  EXPECT_DOUBLE_EQ(m.demand(0), 0.0);        // the controller-side timeout stopped it meanwhile
  m.set_bus_off(false);
  Seen on;
  run(m, on, 1.001, 1.2);
  EXPECT_EQ(on.error_frames, 1);
  EXPECT_TRUE(on.last_bus_error.restarted);
  EXPECT_FALSE(on.last_bus_error.bus_off);
  EXPECT_GT(on.feedback[0][2], 0);
}

TEST(BaseFirmwareModel, NonFiniteOrForeignFramesAreIgnored) {
  BaseFirmwareModel m{BaseModelConfig{}};
  m.advance(0.0);
  m.receive(lynx::encode_velocity_demand(101, 1.0f), 0.0);
  m.receive(lynx::encode_velocity_demand(101, std::numeric_limits<float>::quiet_NaN()), 0.01);
  m.receive(lynx::encode_velocity_demand(105, 4.0f), 0.01);  // not an A300 node
  m.receive(puma::encode_speed_set(2, 1000.0), 0.01);        // other protocol
  EXPECT_DOUBLE_EQ(m.demand(0), 1.0);
  for (std::size_t w = 1; w < 4; ++w) EXPECT_DOUBLE_EQ(m.demand(w), 0.0);
  m.advance(std::numeric_limits<double>::quiet_NaN());
  EXPECT_TRUE(std::isfinite(m.wheel_speed(0)));
}

TEST(BaseFirmwareModel, QueueDropsOldestWhenFull) {
  BaseFirmwareModel m{BaseModelConfig{}};
  m.advance(0.0);
  m.advance(0.2001);  // 10 x 16 feedback + 4 x 28 status = 272 frames > 256
  EXPECT_EQ(m.frames_dropped(), 272u - BaseFirmwareModel::kQueueCapacity);
  int n = 0;
  can::Frame f;
  while (m.pop(f)) ++n;
  EXPECT_EQ(n, static_cast<int>(BaseFirmwareModel::kQueueCapacity));
}

TEST(BaseFirmwareModel, SteadyStateAllocatesNothing) {
  BaseFirmwareModel m{BaseModelConfig{}};
  Seen s;
  run(m, s, 0.0, 0.2, {1.0, 1.0, 1.0, 1.0}, true);  // warm up
  tnr::test::AllocationCounter c;
  run(m, s, 0.201, 1.2, {1.0, -1.0, 0.5, 2.0}, true);
  m.set_estop(true);
  run(m, s, 1.201, 1.3);
  m.set_bus_off(true);
  run(m, s, 1.301, 1.4);
  EXPECT_EQ(c.count(), 0u);
  EXPECT_GT(s.feedback[0][2], 50);
}

// ---- Puma ----

TEST(BaseFirmwareModelPuma, AnswersReadsOnlyAndStreamsNothing) {
  BaseFirmwareModel m{puma_config()};
  m.advance(0.0);
  m.advance(1.0);
  can::Frame f;
  EXPECT_FALSE(m.pop(f));  // a Puma controller speaks when spoken to
  puma::Decoded d;
  ASSERT_TRUE(read(m, puma::Id::StatusBusVoltage, 3, 1.0, d));
  EXPECT_NEAR(d.value, 26.5, 1.0 / 256);
  ASSERT_TRUE(read(m, puma::Id::StatusSpeed, 3, 1.0, d));
  EXPECT_DOUBLE_EQ(d.value, 0.0);
  ASSERT_TRUE(read(m, puma::Id::StatusFault, 3, 1.0, d));
  EXPECT_EQ(d.integer, 0u);
  ASSERT_TRUE(read(m, puma::Id::StatusControlMode, 3, 1.0, d));
  EXPECT_EQ(d.integer, static_cast<std::uint32_t>(puma::ControlMode::Voltage));
  ASSERT_TRUE(read(m, puma::Id::StatusTemperature, 3, 1.0, d));
  EXPECT_GT(d.value, 0.0);
  ASSERT_TRUE(read(m, puma::Id::StatusCurrent, 3, 1.0, d));
  EXPECT_GE(d.value, 0.0);
  ASSERT_TRUE(read(m, puma::Id::StatusPosition, 3, 1.0, d));
  EXPECT_FALSE(read(m, puma::Id::StatusSpeed, 9, 1.0, d));  // no such device
  m.receive(puma::encode_read_request(puma::Id::StatusSpeed, 3), 1.0);
  ASSERT_TRUE(m.pop(f));
  EXPECT_EQ(f.can_id, 0x80000000u | 0x02021543u);  // the reply carries the request's id
  EXPECT_EQ(f.len, 4);
}

TEST(BaseFirmwareModelPuma, PowerFlagIsSetAtBootAndClearedByWritingOne) {
  BaseFirmwareModel m{puma_config()};
  puma::Decoded d;
  ASSERT_TRUE(read(m, puma::Id::StatusPower, 2, 0.0, d));
  EXPECT_EQ(d.integer, 1u);
  m.receive(puma::encode_u8(puma::Id::StatusPower, 2, 0), 0.01);  // 0 is not the clearing value
  ASSERT_TRUE(read(m, puma::Id::StatusPower, 2, 0.02, d));
  EXPECT_EQ(d.integer, 1u);
  m.receive(puma::encode_u8(puma::Id::StatusPower, 2, 1), 0.03);  // host writes 1, expects 0
  ASSERT_TRUE(read(m, puma::Id::StatusPower, 2, 0.04, d));
  EXPECT_EQ(d.integer, 0u);
  ASSERT_TRUE(read(m, puma::Id::StatusPower, 3, 0.05, d));  // per device
  EXPECT_EQ(d.integer, 1u);
}

TEST(BaseFirmwareModelPuma, StartupSequenceThenDrive) {
  const BaseModelConfig c = puma_config();
  BaseFirmwareModel m{c};
  puma::StartupSettings st;
  st.encoder_lines = 1024;
  st.p = 0.75;
  st.i = 0.125;
  st.d = 0.0625;
  double t = 0.0;
  // Before speed mode, a speed setpoint moves nothing.
  m.receive(puma::encode_speed_set(2, puma::wheel_rad_s_to_motor_rpm(1.0, c.gear_ratio)), t);
  m.advance(t += 0.3);
  EXPECT_DOUBLE_EQ(m.wheel_speed(0), 0.0);
  for (std::uint8_t dev : c.puma_devices) {
    for (const auto& f : puma::startup_sequence(dev, st)) m.receive(f, t);
  }
  puma::Decoded d;
  for (std::uint8_t dev : c.puma_devices) {
    ASSERT_TRUE(read(m, puma::Id::StatusPower, dev, t, d));
    EXPECT_EQ(d.integer, 0u);
    ASSERT_TRUE(read(m, puma::Id::PositionRef, dev, t, d));
    EXPECT_EQ(d.integer, puma::kRefEncoder);
    ASSERT_TRUE(read(m, puma::Id::SpeedRef, dev, t, d));
    EXPECT_EQ(d.integer, puma::kRefQuadEncoder);
    ASSERT_TRUE(read(m, puma::Id::ConfigEncoderLines, dev, t, d));
    EXPECT_EQ(d.integer, 1024u);
    ASSERT_TRUE(read(m, puma::Id::StatusControlMode, dev, t, d));
    EXPECT_EQ(d.integer, static_cast<std::uint32_t>(puma::ControlMode::Speed));
    ASSERT_TRUE(read(m, puma::Id::SpeedP, dev, t, d));
    EXPECT_DOUBLE_EQ(d.value, 0.75);
    ASSERT_TRUE(read(m, puma::Id::SpeedI, dev, t, d));
    EXPECT_DOUBLE_EQ(d.value, 0.125);
    ASSERT_TRUE(read(m, puma::Id::SpeedD, dev, t, d));
    EXPECT_DOUBLE_EQ(d.value, 0.0625);
  }
  // Drive wheel RL (device 2) at 1 rad/s = 754.39 RPM, re-sent every 20 ms.
  const double rpm = puma::wheel_rad_s_to_motor_rpm(1.0, c.gear_ratio);
  for (int k = 0; k < 50; ++k) {
    m.receive(puma::encode_speed_set(2, rpm), t);
    m.advance(t += 0.02);
  }
  EXPECT_NEAR(m.demand(0), 1.0, 1e-6);
  EXPECT_NEAR(m.wheel_speed(0), 1.0, 1e-4);
  ASSERT_TRUE(read(m, puma::Id::StatusSpeed, 2, t, d));
  EXPECT_NEAR(d.value, rpm, 0.01);
  ASSERT_TRUE(read(m, puma::Id::SpeedSet, 2, t, d));
  EXPECT_NEAR(d.value, rpm, 1.0 / 65536);
  ASSERT_TRUE(read(m, puma::Id::StatusPosition, 2, t, d));
  EXPECT_NEAR(puma::motor_rev_to_wheel_rad(d.value, c.gear_ratio), m.wheel_travel(0), 1e-3);
  // Stop sending: the modelled controller timeout zeroes the demand.
  m.advance(t + 1.0);
  EXPECT_DOUBLE_EQ(m.demand(0), 0.0);
}

TEST(BaseFirmwareModelPuma, FaultBitsEstopAndSilence) {
  BaseFirmwareModel m{puma_config()};
  puma::Decoded d;
  m.set_error_flags(1, puma::kFaultTemperature);
  ASSERT_TRUE(read(m, puma::Id::StatusFault, 3, 0.0, d));
  EXPECT_EQ(d.integer, puma::kFaultTemperature);
  ASSERT_TRUE(read(m, puma::Id::StatusFault, 2, 0.0, d));
  EXPECT_EQ(d.integer, 0u);
  m.set_estop(true);
  ASSERT_TRUE(read(m, puma::Id::StatusFault, 2, 0.01, d));
  EXPECT_EQ(d.integer, puma::kFaultBusVoltage);
  ASSERT_TRUE(read(m, puma::Id::StatusBusVoltage, 2, 0.01, d));
  EXPECT_DOUBLE_EQ(d.value, 0.0);
  m.set_estop(false);
  m.set_silent(3, true);
  EXPECT_FALSE(read(m, puma::Id::StatusSpeed, 5, 0.02, d));
  EXPECT_TRUE(read(m, puma::Id::StatusSpeed, 4, 0.02, d));
  m.set_bus_off(true);
  can::Frame f;
  ASSERT_TRUE(m.pop(f));
  can::BusError e;
  ASSERT_TRUE(can::decode_error_frame(f, e));
  EXPECT_TRUE(e.bus_off);
  EXPECT_FALSE(read(m, puma::Id::StatusSpeed, 4, 0.03, d));
}

TEST(BaseFirmwareModelPuma, DirectionSigns) {
  // Devices 4 and 5 (FR, RR) have direction -1: a positive setpoint turns them backwards, and
  // their speed and position read back in their own sense.
  const BaseModelConfig c = puma_config();
  BaseFirmwareModel m{c};
  double t = 0.0;
  for (std::uint8_t dev : c.puma_devices) {
    for (const auto& f : puma::startup_sequence(dev, {})) m.receive(f, t);
  }
  const double rpm = puma::wheel_rad_s_to_motor_rpm(1.0, c.gear_ratio);
  for (int k = 0; k < 50; ++k) {
    for (std::uint8_t dev : c.puma_devices) m.receive(puma::encode_speed_set(dev, rpm), t);
    m.advance(t += 0.02);
  }
  EXPECT_NEAR(m.demand(0), 1.0, 1e-6);
  EXPECT_NEAR(m.demand(1), 1.0, 1e-6);
  EXPECT_NEAR(m.demand(2), -1.0, 1e-6);
  EXPECT_NEAR(m.demand(3), -1.0, 1e-6);
  EXPECT_LT(m.wheel_travel(3), -0.9);
  puma::Decoded d;
  ASSERT_TRUE(read(m, puma::Id::StatusSpeed, 5, t, d));
  EXPECT_NEAR(d.value, rpm, 0.01);  // the device's own sense: what it was told
  ASSERT_TRUE(read(m, puma::Id::StatusPosition, 5, t, d));
  EXPECT_NEAR(puma::motor_rev_to_wheel_rad(d.value, c.gear_ratio) * c.puma_directions[3], m.wheel_travel(3), 1e-3);
}

TEST(BaseFirmwareModelPuma, FaultedWheelDoesNotDrive) {
  const BaseModelConfig c = puma_config();
  BaseFirmwareModel m{c};
  for (const auto& f : puma::startup_sequence(2, {})) m.receive(f, 0.0);
  m.set_error_flags(0, puma::kFaultCurrent);
  double t = 0.0;
  for (int k = 0; k < 25; ++k) {
    m.receive(puma::encode_speed_set(2, 500.0), t);
    m.advance(t += 0.02);
  }
  EXPECT_GT(m.demand(0), 0.0);
  EXPECT_DOUBLE_EQ(m.wheel_speed(0), 0.0);
}
