#include "tnr/odom_replay.hpp"

#include <algorithm>
#include <cstdio>

namespace tnr::tools {

bool OdomReplay::run(drivers::CanBus& bus) {
  std::array<fw::can::Frame, drivers::BaseDriver::kMaxFramesPerTick> scratch{};
  drivers::TimedFrame f;
  double next_tick = 0;
  for (;;) {
    if (stop && stop->load(std::memory_order_relaxed)) return true;
    const drivers::CanReadStatus st = bus.read(f, read_timeout);
    if (st == drivers::CanReadStatus::Timeout) continue;
    if (st == drivers::CanReadStatus::Error) {
      error = std::string(bus.message());
      return false;
    }
    if (st != drivers::CanReadStatus::Frame) return true;
    if (check_clock && started && f.stamp_s < last - kClockBackToleranceS) {  // last: the latest stamp so far
      char buf[160];
      std::snprintf(buf, sizeof buf, "the log's clock steps back %.3f s at frame %llu (to %.6f after %.6f)", last - f.stamp_s,
                    static_cast<unsigned long long>(bus.counters().frames_in), f.stamp_s, last);
      error = buf;
      bad_log = true;
      return false;
    }
    if (!started) {
      started = true;
      first = last = next_tick = f.stamp_s;
    }
    last = std::max(last, f.stamp_s);
    while (next_tick <= f.stamp_s) {
      // Every fault the watchdogs raise once running is one the robot would have stopped for.
      if (!resumed) resumed = driver.resume(next_tick) == drivers::ResumeStatus::Running;
      if (resumed) {
        driver.tick(next_tick, scratch);
        faults_seen |= driver.status().faults;
      }
      next_tick += period;
    }
    const std::uint64_t updates = driver.odometry().updates();
    driver.on_frame(f.frame, f.stamp_s);
    if (on_odometry && driver.odometry().updates() != updates)
      on_odometry(driver.odometry().stamp_s(), driver.odometry().pose());
    if (resumed) faults_seen |= driver.status().faults;
  }
}

}  // namespace tnr::tools
