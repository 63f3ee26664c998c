#pragma once
// Wheel odometry from a base source (can://, candump://, sim://) on its own thread, handed to
// the perception loop (teach, repeat) by time: the loop asks for the odometry that covers a
// scan and waits until the base has reported past the scan's end. The same code serves live
// buses and captures; with a capture the base thread is held back (backpressure) so that it
// never runs more than `horizon_s` ahead of the lidar, which keeps the shared ring bounded.
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "tnr/base_settings.hpp"
#include "tnr/drivers/can_bus.hpp"
#include "tnr/localisation/odometry_track.hpp"

namespace tnr::tools {

class OdometryFeed {
 public:
  // `capture`: the source is a recording (hold the reader back); live buses are never held.
  OdometryFeed(std::unique_ptr<drivers::CanBus> bus, const BaseSettings& settings, std::size_t capacity,
               bool capture, double horizon_s = 2.0);
  ~OdometryFeed();
  OdometryFeed(const OdometryFeed&) = delete;
  OdometryFeed& operator=(const OdometryFeed&) = delete;

  void start();
  void stop();
  // Appends to `track` every new sample, waiting (up to timeout_s of wall time) until one is at
  // or after `t` or the source has ended. True when the odometry covers t.
  bool cover(double t, loc::OdometryTrack& track, double timeout_s);
  bool ended() const;
  std::string error() const;          // why the source failed, or empty
  std::uint32_t faults_seen() const;  // the base driver's watchdog faults over the run
  std::uint64_t samples() const;
  // The log's malformed lines, counted and the first few named (after stop()).
  std::uint64_t malformed_lines() const { return bus_->counters().malformed; }
  std::string first_malformed() const { return std::string(bus_->first_malformed()); }

 private:
  void run();
  std::unique_ptr<drivers::CanBus> bus_;
  BaseSettings settings_;
  bool capture_;
  double horizon_s_;
  mutable std::mutex mutex_;
  std::condition_variable changed_;
  std::vector<loc::OdometrySample> pending_;  // produced, not yet handed over (bounded by the horizon)
  double consumer_time_ = -1e300;             // the latest time the consumer asked for
  bool ended_ = false, stop_ = false;
  std::atomic<bool> stop_flag_{false};
  std::string error_;
  std::uint32_t faults_ = 0;
  std::uint64_t samples_ = 0;
  std::thread thread_;
};

}  // namespace tnr::tools
