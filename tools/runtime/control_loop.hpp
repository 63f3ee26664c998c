#pragma once
// The control thread of the closed-loop repeat (docs/DESIGN.md "Real time"): at control_hz it
//   1. takes the base's frames from the bus into drivers::BaseDriver (odometry, watchdogs),
//   2. hands each new odometry sample to perception (a bounded single-producer ring),
//   3. moves the newest localised pose by the odometry since its scan, so the tracker always
//      uses a pose at most one control period old,
//   4. asks the path tracker for (v, w) and the safety monitor whether it may drive,
//   5. commands the driver (or stops it at once) and writes the demand frames to the bus.
// The base bus is read here, not on a separate I/O thread: its reads never block (timeout 0)
// and a control period is what bounds their age anyway. Everything is sized at construction;
// a running loop allocates nothing (counted: allocations_after_start()).
#include <array>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <span>
#include <thread>

#include "runtime/drive_config.hpp"
#include "runtime/latency_histogram.hpp"
#include "runtime/latest_slot.hpp"
#include "runtime/node_corridor.hpp"
#include "runtime/path_tracker.hpp"
#include "runtime/perception_output.hpp"
#include "runtime/safety_monitor.hpp"
#include "runtime/spsc_ring.hpp"
#include "tnr/drivers/base_driver.hpp"
#include "tnr/drivers/can_bus.hpp"
#include "tnr/localisation/odometry_track.hpp"

namespace tnr::runtime {

// What the loop publishes every period, for progress lines and `tnr status`.
struct ControlStatus {
  double now_s = 0;
  bool acquired = false;   // localised at least once: the tracker runs
  bool driving = false;    // safety allows it and the route is not done
  bool completed = false;  // reached the route's end
  bool finished = false;   // the loop has ended (completed, latched stop, gave up)
  std::uint32_t causes = 0;
  std::uint32_t node_index = 0, lap = 0;
  double along_track_m = 0, cross_track_m = 0, lateral_error_m = 0;
  double v_cmd_m_s = 0, w_cmd_rad_s = 0, speed_m_s = 0;
  double distance_m = 0;
  double obstacle_distance_m = 1e300, obstacle_x_m = 0, obstacle_y_m = 0;  // the nearest ahead, map frame
  std::uint64_t stops = 0, ticks = 0;
  std::uint32_t last_stop_reason = 0xffffffffu;  // StopReason of the newest stop; all ones: none yet
};

struct ControlShared {
  LatestSlot<PerceptionOutput> perception;       // perception -> control
  SpscRing<loc::OdometrySample> odometry;        // control -> perception
  LatestSlot<ControlStatus> status;              // control -> anyone
  std::atomic<double> last_lidar_packet_s{0};    // perception's I/O -> control
  std::atomic<bool> operator_stop{false};        // Ctrl-C / SIGTERM
  std::atomic<double> perception_alive_s{0};     // perception's loop, each pass (UTC s): the watchdog's
  explicit ControlShared(std::size_t odometry_capacity) : odometry(odometry_capacity) {}
};

struct ControlReport {
  LatencyHistogram pose_to_demand_ms;  // a new pose published -> the first demand frame using it
  LatencyHistogram period_jitter_ms;   // |actual start - scheduled start| of each period
  std::uint64_t ticks = 0;       // scheduled periods (command_hz)
  std::uint64_t pose_ticks = 0;  // extra ones, run when a new pose arrived between two periods
  std::uint64_t odometry_dropped = 0, write_failures = 0, frames_in = 0;
  double started_s = 0, ended_s = 0, first_drive_s = -1;
  double distance_m = 0;
  bool completed = false, gave_up = false, never_localised = false;
  std::uint32_t laps_completed = 0;  // laps round a closed route finished (the last: completed)
  std::uint64_t allocations_after_start = 0;
  bool allocations_counted = false;
  std::uint32_t base_faults = 0;  // the driver's fault bits seen
};

class ControlLoop {
 public:
  static constexpr std::chrono::milliseconds kPosePoll{1};

  // `bus`, `tracker`, `safety`, `shared` and `corridors` must outlive the loop. `corridors`:
  // the map's envelope by node index (empty: the safety monitor's own tolerance).
  ControlLoop(const DriveConfig& config, drivers::CanBus& bus, const drivers::BaseDriverConfig& base,
              const PathTracker& tracker, SafetyMonitor& safety, ControlShared& shared,
              std::span<const NodeCorridor> corridors = {});
  ~ControlLoop();
  ControlLoop(const ControlLoop&) = delete;
  ControlLoop& operator=(const ControlLoop&) = delete;

  void start();
  // Asks the loop to end (it stops the base first) and joins it.
  void join();
  bool finished() const noexcept { return finished_.load(std::memory_order_acquire); }
  // Valid after join().
  const ControlReport& report() const noexcept { return report_; }
  const drivers::BaseDriver& driver() const noexcept { return driver_; }

 private:
  void run() noexcept;
  void tick(double now_s) noexcept;
  void read_bus(double now_s) noexcept;
  void write_demands(double now_s) noexcept;
  bool pose_now(const PerceptionOutput& p, double& x, double& y, double& yaw) const noexcept;

  DriveConfig config_;
  drivers::CanBus& bus_;
  drivers::BaseDriver driver_;
  const PathTracker& tracker_;
  SafetyMonitor& safety_;
  ControlShared& shared_;
  std::span<const NodeCorridor> corridors_;
  ControlReport report_;
  std::array<fw::can::Frame, drivers::BaseDriver::kMaxFramesPerTick> out_{};
  std::thread thread_;
  std::atomic<bool> quit_{false}, finished_{false};
  // Loop state.
  std::uint64_t odometry_updates_ = 0, pose_version_ = 0;
  bool pose_pending_ = false;  // a new pose not yet used by a demand frame
  double pose_published_s_ = 0;
  double along_hint_m_ = 0;
  std::uint32_t lap_ = 0;  // the perception's lap the hint belongs to
  bool acquired_ = false, completed_ = false, running_ = false;
  double completed_since_s_ = -1, started_s_ = 0;
  double last_x_ = 0, last_y_ = 0;
  bool have_last_ = false;
};

}  // namespace tnr::runtime
