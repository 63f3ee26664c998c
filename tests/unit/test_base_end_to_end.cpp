// The base driver and the firmware model end to end, over a socketpair carrying can_frames
// (the same SocketCanBus read/write code as a real can0), in two threads on the real clock:
// the firmware thread runs the model, the control thread runs the driver at 50 Hz. Each
// injected fault must stop the base within its deadline, and the base must stay stopped
// until resumed.
#include <gtest/gtest.h>
#include <sys/socket.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <functional>
#include <thread>
#include <vector>

#include "tnr/drivers/base_driver.hpp"
#include "tnr/drivers/socketcan_bus.hpp"
#include "tnr/firmware_iface/base_firmware_model.hpp"

using namespace tnr::drivers;
using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

namespace {

double now_s() { return std::chrono::duration<double>(Clock::now().time_since_epoch()).count(); }

// Injections the control thread asks of the firmware thread (the model lives there alone).
struct Injection {
  std::atomic<int> silent_wheel{-1};
  std::atomic<bool> estop{false}, bus_off{false};
  std::atomic<std::uint32_t> error_flags{0};  // on wheel 2
};

class Rig {
 public:
  explicit Rig(tnr::fw::BaseProtocol protocol) {
    model_config.protocol = protocol;
    driver_config.protocol = protocol;
    if (protocol == tnr::fw::BaseProtocol::Puma) {
      driver_config.nodes = {2, 3, 4, 5};
      driver_config.gear_ratio = model_config.gear_ratio;
      driver_config.geometry = {0.1651, 0.555, 1.875};
      driver_config.limits = {1.0, 3.0, 2.0, 6.0};
    }
    int sv[2];
    EXPECT_EQ(::socketpair(AF_UNIX, SOCK_SEQPACKET, 0, sv), 0);
    host = std::move(SocketCanBus::from_descriptor(sv[0], {}, "host").bus);
    firmware_bus = std::move(SocketCanBus::from_descriptor(sv[1], {}, "firmware").bus);
    firmware = std::thread([this] { run_firmware(); });
  }
  ~Rig() {
    stop = true;
    firmware.join();
  }

  // The control thread: pumps the driver for `seconds`, commanding (v, w) every tick.
  void drive(BaseDriver& d, double seconds, double v, double w) {
    std::array<tnr::fw::can::Frame, BaseDriver::kMaxFramesPerTick> out{};
    auto next = Clock::now();
    const auto end = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
    TimedFrame f;
    while (Clock::now() < end) {
      const auto wait = std::chrono::duration_cast<std::chrono::milliseconds>(next - Clock::now());
      if (host->read(f, std::max(wait, 0ms)) == CanReadStatus::Frame) d.on_frame(f.frame, now_s());
      if (Clock::now() >= next) {
        const double t = now_s();
        if (std::isfinite(v)) d.command(v, w, t);
        const std::size_t n = d.tick(t, out);
        for (std::size_t i = 0; i < n; ++i) host->write(out[i]);
        next += 20ms;
      }
    }
  }
  // Pumps until resume() succeeds (at most 1 s).
  bool start(BaseDriver& d) {
    for (int i = 0; i < 50; ++i) {
      drive(d, 0.02, NAN, 0);
      if (d.resume(now_s()) == ResumeStatus::Running) return true;
    }
    return false;
  }

  tnr::fw::BaseModelConfig model_config;
  BaseDriverConfig driver_config;
  Injection inject;
  std::atomic<double> truth_left_travel{0}, truth_right_travel{0}, truth_demand{0};

 private:
  void run_firmware() {
    tnr::fw::BaseFirmwareModel model(model_config);
    TimedFrame f;
    int silent = -1;
    bool estop = false, bus_off = false;
    std::uint32_t flags = 0;
    while (!stop) {
      if (inject.silent_wheel != silent) {
        if (silent >= 0) model.set_silent(static_cast<std::size_t>(silent), false);
        silent = inject.silent_wheel;
        if (silent >= 0) model.set_silent(static_cast<std::size_t>(silent), true);
      }
      if (inject.estop != estop) model.set_estop(estop = inject.estop);
      if (inject.bus_off != bus_off) model.set_bus_off(bus_off = inject.bus_off);
      if (inject.error_flags != flags) model.set_error_flags(2, flags = inject.error_flags);
      while (firmware_bus->read(f, 1ms) == CanReadStatus::Frame) model.receive(f.frame, now_s());
      model.advance(now_s());
      tnr::fw::can::Frame out;
      while (model.pop(out)) firmware_bus->write(out);
      truth_left_travel = 0.5 * (model.wheel_travel(0) + model.wheel_travel(1));
      truth_right_travel = 0.5 * (model.wheel_travel(2) + model.wheel_travel(3));
      truth_demand = model.demand(0);
    }
  }

  std::unique_ptr<SocketCanBus> host, firmware_bus;
  std::atomic<bool> stop{false};
  std::thread firmware;
};

}  // namespace

class BaseEndToEnd : public ::testing::TestWithParam<tnr::fw::BaseProtocol> {};

TEST_P(BaseEndToEnd, DrivesAnArcAndItsOdometryMatchesTheWheels) {
  Rig rig(GetParam());
  BaseDriver d(rig.driver_config);
  ASSERT_TRUE(rig.start(d)) << "faults " << d.status().faults;
  const double l0 = rig.truth_left_travel, r0 = rig.truth_right_travel;
  rig.drive(d, 1.5, 0.5, 0.3);
  EXPECT_EQ(d.status().state, BaseState::Running);
  EXPECT_GT(d.odometry().pose().x, 0.4);
  EXPECT_GT(d.odometry().pose().yaw, 0.2);
  // The odometry's side travel equals the model's wheels to within one feedback period.
  const double r = rig.driver_config.geometry.wheel_radius_m;
  const double truth_left = (rig.truth_left_travel - l0) * r, truth_right = (rig.truth_right_travel - r0) * r;
  const double truth_yaw = (truth_right - truth_left) / rig.driver_config.geometry.effective_track();
  EXPECT_NEAR(d.odometry().pose().yaw, truth_yaw, 0.03);
  EXPECT_NEAR(d.odometry().distance_m(), 0.5 * (truth_left + truth_right), 0.03);
  // Stop: the demands go to zero and the wheels follow.
  d.stop();
  rig.drive(d, 0.3, NAN, 0);
  EXPECT_NEAR(rig.truth_demand, 0.0, 1e-9);
}

TEST_P(BaseEndToEnd, EachInjectedFaultStopsTheBaseUntilResumed) {
  Rig rig(GetParam());
  BaseDriver d(rig.driver_config);
  ASSERT_TRUE(rig.start(d));
  struct Case {
    const char* name;
    std::uint32_t expected;
    std::function<void(bool)> set;
  };
  std::vector<Case> cases = {
      {"silent node", kFaultFeedbackLost, [&](bool on) { rig.inject.silent_wheel = on ? 1 : -1; }},
      {"controller error", kFaultController, [&](bool on) { rig.inject.error_flags = on ? 0x4u : 0u; }},
      {"bus off", kFaultBusOff, [&](bool on) { rig.inject.bus_off = on; }},
  };
  if (GetParam() == tnr::fw::BaseProtocol::Lynx)
    cases.push_back({"e-stop", kFaultEstop, [&](bool on) { rig.inject.estop = on; }});
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    rig.drive(d, 0.4, 0.3, 0.0);
    ASSERT_EQ(d.status().state, BaseState::Running);
    ASSERT_GT(d.demanded_v(), 0.1);
    c.set(true);
    rig.drive(d, 0.3, 0.3, 0.0);  // a node's silence must be caught in 100 ms + one period
    EXPECT_EQ(d.status().state, BaseState::Fault);
    EXPECT_TRUE(d.status().faults & c.expected) << "faults " << d.status().faults;
    EXPECT_EQ(d.demanded_v(), 0.0);
    EXPECT_EQ(d.resume(now_s()), ResumeStatus::FaultPresent);  // the cause is still there
    c.set(false);
    rig.drive(d, 0.3, 0.3, 0.0);
    EXPECT_EQ(d.status().state, BaseState::Fault);  // it does not restart by itself
    EXPECT_EQ(d.demanded_v(), 0.0);
    EXPECT_EQ(d.resume(now_s()), ResumeStatus::Running);
  }
}

INSTANTIATE_TEST_SUITE_P(Protocols, BaseEndToEnd,
                         ::testing::Values(tnr::fw::BaseProtocol::Lynx, tnr::fw::BaseProtocol::Puma),
                         [](const auto& info) { return info.param == tnr::fw::BaseProtocol::Lynx ? "lynx" : "puma"; });
