#include "tnr/odom_replay.hpp"

namespace tnr::tools {

bool OdomReplay::run(drivers::CanBus& bus) {
  std::array<fw::can::Frame, drivers::BaseDriver::kMaxFramesPerTick> scratch{};
  drivers::TimedFrame f;
  double next_tick = 0;
  for (;;) {
    if (stop && stop->load(std::memory_order_relaxed)) return true;
    const drivers::CanReadStatus st = bus.read(f, read_timeout);
    if (st == drivers::CanReadStatus::Timeout) continue;
    if (st == drivers::CanReadStatus::Error) return false;
    if (st != drivers::CanReadStatus::Frame) return true;
    if (!started) {
      started = true;
      first = next_tick = f.stamp_s;
    }
    last = f.stamp_s;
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
