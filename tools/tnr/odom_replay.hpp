#pragma once
// A base log replayed through the base driver on the log's clock, as `tnr odom` and
// `tnr demo` read it: frames to the driver, its watchdogs ticking every control period once
// every controller has reported (as on the robot), and the faults it would have raised.
#include <array>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <string>

#include "tnr/base_settings.hpp"
#include "tnr/drivers/base_driver.hpp"
#include "tnr/drivers/can_bus.hpp"

namespace tnr::tools {

struct OdomReplay {
  explicit OdomReplay(const BaseSettings& settings) : driver(settings.driver), period(1.0 / settings.driver.demand_hz) {}
  // Reads `bus` to its end. False when it failed: `error` says why (the bus's message, or the
  // log's clock running backwards).
  bool run(drivers::CanBus& bus);

  drivers::BaseDriver driver;
  double period;
  bool started = false, resumed = false;
  double first = 0, last = 0;
  // Called after every frame that advanced the odometry (teach and repeat collect the track).
  std::function<void(double stamp_s, const drivers::Pose2&)> on_odometry;
  // Live buses: how long one read waits, and a flag that ends run() early when set.
  std::chrono::milliseconds read_timeout{0};
  const std::atomic<bool>* stop = nullptr;
  std::uint32_t faults_seen = 0;
  // A log whose clock steps back by more than this is refused (a replay would drive backwards in
  // time); live buses stamp on arrival and are not checked.
  bool check_clock = true;
  std::string error;
  bool bad_log = false;  // the error is the log's (exit 2), not the bus's
};

inline constexpr double kClockBackToleranceS = 0.1;

}  // namespace tnr::tools
