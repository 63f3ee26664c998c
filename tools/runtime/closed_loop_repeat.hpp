#pragma once
// The onboard runtime of `tnr repeat --drive`: the robot drives its taught route.
//   I/O + perception (the calling thread): the lidar socket, revolution assembly, and per scan
//     the repeat localiser (de-skew, elevation map, ICP against the node behind the robot) and
//     the obstacle corridor; the result goes to the control thread through a latest-value slot.
//     The socket's kernel buffer (lidar.yaml receive_buffer_bytes) holds the packets that
//     arrive while a scan is being localised.
//   control (its own thread, control_hz): ControlLoop: the base bus, tracker, safety, demands.
//   background: the localiser's node prefetcher (its own thread, as in replayed repeats).
// Hand-offs are a LatestSlot and an SpscRing; no lock on the perception or control path; every
// buffer is sized here, before the threads start.
#include <Eigen/Geometry>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "runtime/control_loop.hpp"
#include "runtime/latency_histogram.hpp"
#include "tnr/drivers/base_driver.hpp"
#include "tnr/drivers/can_bus.hpp"
#include "tnr/lidar_settings.hpp"
#include "tnr/localisation/repeat_localiser.hpp"

namespace tnr::runtime {

struct ClosedLoopOptions {
  DriveConfig drive;
  double offset_m = 0;         // drive this far left of the taught path (seed 001's passes)
  double off_path_m = 0.75;    // the map's lateral tolerance (its prune y semi-axis)
  // The map's envelope by node index (runtime/node_corridor.hpp): the off-path rule and the
  // tracker's offset keep inside it (the tracker `tracker_margin_m` from its edges). Empty: none.
  std::vector<NodeCorridor> corridors;
  double tracker_margin_m = 0.1;
  double robot_height_m = 0.8; // the elevation map's robot height: above it is overhead
  std::size_t odometry_capacity = 4096;
};

struct ClosedLoopResult {
  ControlReport control;
  std::vector<StopRecord> stops;
  LatencyHistogram scan_to_pose_ms;  // a scan's last packet received -> its pose published
  // ... in its parts: last packet -> perception has the scan (assembly, the thread busy with
  // the one before), the wait for odometry covering its end, the localiser, the obstacle rule.
  LatencyHistogram scan_queue_ms, odometry_wait_ms, localise_ms, obstacle_ms;
  std::uint64_t scans = 0, scans_without_odometry = 0;
  std::uint64_t perception_allocations_after_start = 0;
  std::string error;       // why the run could not start or ended early (lidar source failed)
  bool bad_input = false;  // the source URI is at fault (exit 2)
  bool stopped = false;    // `stop` asked for the end (operator)
  double command_hz = 0;   // demand periods per second over the run
};

class ClosedLoopRepeat {
 public:
  using ScanObserver = std::function<void(const loc::RepeatStep&, const PerceptionOutput&)>;

  // Everything given must outlive run(). `localiser` must be started.
  ClosedLoopRepeat(const ClosedLoopOptions& options, loc::RepeatLocaliser& localiser, const loc::TaughtPath& path,
                   SpeedProfile profile, const Eigen::Isometry3d& base_from_sensor);

  // Drives until the route is completed, a latched stop (base fault, operator), a stop that
  // outlasts give_up_after_s, no localisation within acquire_timeout_s, `stop()` returning
  // true (the operator: the robot is stopped first), or the lidar source failing.
  // `observe` sees every scan on the perception thread (it must not allocate).
  ClosedLoopResult run(const std::string& lidar_uri, const tools::LidarSettings& lidar, drivers::CanBus& bus,
                       const drivers::BaseDriverConfig& base, const std::function<bool()>& stop,
                       const ScanObserver& observe);

  ControlShared& shared() noexcept { return shared_; }

 private:
  ClosedLoopOptions options_;
  loc::RepeatLocaliser& localiser_;
  const loc::TaughtPath& path_;
  PathTracker tracker_;
  Eigen::Isometry3d base_from_sensor_;
  ControlShared shared_;
};

// The taught speed profile of a map: node i's stretch at the speed the robot had between node i
// and node i + 1 when taught (arc length on the taught path over the nodes' time difference).
SpeedProfile taught_speed_profile(const loc::TaughtPath& path, const std::vector<Eigen::Vector2d>& node_xy,
                                  const std::vector<double>& node_time_s);

}  // namespace tnr::runtime
