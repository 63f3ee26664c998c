#include "runtime/closed_loop_repeat.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <thread>

#include "runtime/alloc_probe.hpp"
#include "runtime/obstacle_corridor.hpp"
#include "tnr/drivers/hdl32e_driver.hpp"

namespace tnr::runtime {
namespace {

double utc_now_s() noexcept {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

// Perception: each scan localised, checked for obstacles and published to the control loop.
class PerceptionSink final : public drivers::ScanSink {
 public:
  PerceptionSink(loc::RepeatLocaliser& localiser, const loc::TaughtPath& path, ControlShared& shared,
                 const ClosedLoopOptions& options, const Eigen::Isometry3d& base_from_sensor,
                 const ClosedLoopRepeat::ScanObserver& observe, ClosedLoopResult& result)
      : localiser_(localiser), path_(path), shared_(shared), options_(options), base_from_sensor_(base_from_sensor),
        observe_(observe), result_(result), track_(options.odometry_capacity), corridor_(options.drive.safety) {
    track_.set_max_extrapolation_s(kOdometryLead_s);
  }

  void on_scan(fw::Scan& scan) override {
    if (scan.empty()) return;
    const double t = scan.info().end_time_s;
    const double received_s = utc_now_s();
    result_.scan_queue_ms.add((received_s - t) * 1000.0);
    if (!cover(t)) {
      ++result_.scans_without_odometry;
      return;
    }
    const double covered_s = utc_now_s();
    result_.odometry_wait_ms.add((covered_s - received_s) * 1000.0);
    const loc::RepeatStep step = localiser_.on_scan(scan, track_);
    const double localised_s = utc_now_s();
    result_.localise_ms.add((localised_s - covered_s) * 1000.0);
    have_pose_ = have_pose_ || step.localised;
    PerceptionOutput out;
    out.scan_time_s = t;
    out.have_pose = have_pose_;
    out.localised = step.localised;
    out.lost = step.state == loc::RepeatState::Lost && have_pose_;
    out.node_index = static_cast<std::uint32_t>(step.node_index);
    out.node_id = step.node_id;
    out.lap = step.lap;
    const Eigen::Isometry3d T_map_base = step.T_map_sensor * base_from_sensor_.inverse();
    out.map_x_m = T_map_base.translation().x();
    out.map_y_m = T_map_base.translation().y();
    out.map_yaw_rad = std::atan2(T_map_base.linear()(1, 0), T_map_base.linear()(0, 0));
    const auto odo = track_.at_time(t);
    out.odom_x_m = odo->x;
    out.odom_y_m = odo->y;
    out.odom_yaw_rad = odo->yaw;
    out.along_track_m = step.track.along_track;
    out.cross_track_m = step.track.cross_track;
    CorridorQuery q;
    q.T_map_sensor = step.T_map_sensor;
    q.base_from_sensor = base_from_sensor_;
    q.along_m = step.track.along_track;
    q.offset_m = options_.offset_m;
    q.robot_height_m = options_.robot_height_m;
    if (have_pose_) {
      // Every point of the scan (not the ICP's downsampled cloud, whose points sit anywhere in
      // their 0.25 m voxel), classed by the cell of the elevation map it falls in.
      const ObstacleAhead ob = corridor_.ahead(localiser_.last_points(), localiser_.elevation(), q, path_);
      out.obstacle_distance_m = ob.distance_m;
      out.obstacle_x_m = ob.nearest_xy.x();
      out.obstacle_y_m = ob.nearest_xy.y();
    }
    out.scans = ++result_.scans;
    localised_scans_ += step.localised;
    out.localised_scans = localised_scans_;
    out.inlier_ratio = step.icp.inlier_ratio;
    out.residual_m = step.icp.residual;
    out.published_s = utc_now_s();
    scan_to_pose_max_ms_ = std::max(scan_to_pose_max_ms_, (out.published_s - t) * 1000.0);
    out.scan_to_pose_max_ms = scan_to_pose_max_ms_;
    result_.obstacle_ms.add((out.published_s - localised_s) * 1000.0);
    shared_.perception.publish(out);
    // The scan's end is its last firing, stamped on the host clock by the kernel's receive time.
    result_.scan_to_pose_ms.add((out.published_s - t) * 1000.0);
    if (observe_) observe_(step, out);
    if (result_.scans == 1) allocations_at_start_ = thread_allocations();
  }
  std::uint64_t allocations_since_first_scan() const noexcept {
    return result_.scans ? thread_allocations() - allocations_at_start_ : 0;
  }

 private:
  // The odometry up to the scan's end. The base reports every 20 ms and the control loop reads
  // it every 20 ms, so when a scan ends its latest sample is up to ~40 ms old: the track moves
  // it on at its velocity (kOdometryLead_s) instead of waiting for the next one, which would add
  // that wait to every scan's latency. A base silent for longer is waited for up to 0.1 s.
  static constexpr double kOdometryLead_s = 0.05;
  bool cover(double t) noexcept {
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::milliseconds(100);
    for (;;) {
      loc::OdometrySample s;
      while (shared_.odometry.pop(s)) track_.push(s);
      if (!track_.empty() && track_.latest().t >= t - kOdometryLead_s) return true;
      if (std::chrono::steady_clock::now() > give_up) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  }

  loc::RepeatLocaliser& localiser_;
  const loc::TaughtPath& path_;
  ControlShared& shared_;
  const ClosedLoopOptions& options_;
  Eigen::Isometry3d base_from_sensor_;
  const ClosedLoopRepeat::ScanObserver& observe_;
  ClosedLoopResult& result_;
  loc::OdometryTrack track_;
  ObstacleCorridor corridor_;
  bool have_pose_ = false;
  std::uint64_t allocations_at_start_ = 0, localised_scans_ = 0;
  double scan_to_pose_max_ms_ = 0;
};

}  // namespace

ClosedLoopRepeat::ClosedLoopRepeat(const ClosedLoopOptions& options, loc::RepeatLocaliser& localiser,
                                   const loc::TaughtPath& path, SpeedProfile profile,
                                   const Eigen::Isometry3d& base_from_sensor)
    : options_(options),
      localiser_(localiser),
      path_(path),
      tracker_(options.drive.tracker, path, std::move(profile), options.offset_m),
      base_from_sensor_(base_from_sensor),
      shared_(options.odometry_capacity) {
  tracker_.keep_inside(options_.corridors, options_.tracker_margin_m);
}

ClosedLoopResult ClosedLoopRepeat::run(const std::string& lidar_uri, const tools::LidarSettings& lidar,
                                       drivers::CanBus& bus, const drivers::BaseDriverConfig& base,
                                       const std::function<bool()>& stop, const ScanObserver& observe) {
  ClosedLoopResult result;
  drivers::OpenResult opened = drivers::open_lidar_source(lidar_uri, lidar.source);
  if (!opened.source) {
    result.error = opened.error;
    result.bad_input = opened.bad_input;
    return result;
  }
  drivers::Hdl32eDriver driver(*opened.source, lidar.decoder, lidar.assembler);
  SafetyMonitor safety(options_.drive.safety, options_.off_path_m, base.limits.max_a_m_s2, options_.drive.max_stops);
  PerceptionSink sink(localiser_, path_, shared_, options_, base_from_sensor_, observe, result);
  shared_.last_lidar_packet_s.store(utc_now_s());  // the sensor gets lidar_silent_s to start
  ControlLoop control(options_.drive, bus, base, tracker_, safety, shared_, options_.corridors);
  control.start();
  std::uint64_t packets = 0;
  while (!control.finished()) {
    if (stop && stop()) {
      result.stopped = true;
      break;
    }
    const drivers::DriverStep st = driver.poll(sink, std::chrono::milliseconds(20));
    shared_.perception_alive_s.store(utc_now_s(), std::memory_order_release);
    const std::uint64_t now_packets = opened.source->counters().data_packets;
    if (now_packets != packets) {
      packets = now_packets;
      shared_.last_lidar_packet_s.store(utc_now_s(), std::memory_order_release);
    }
    if (st == drivers::DriverStep::Error || st == drivers::DriverStep::EndOfStream) {
      result.error = "lidar: " + std::string(opened.source->message());
      break;
    }
  }
  control.join();  // stops the base first when it was still driving
  result.control = control.report();
  result.perception_allocations_after_start = sink.allocations_since_first_scan();
  const auto stops = safety.stops();
  result.stops.assign(stops.begin(), stops.end());
  const double span_s = result.control.ended_s - result.control.started_s;
  result.command_hz = span_s > 0 ? static_cast<double>(result.control.ticks) / span_s : 0.0;
  return result;
}

SpeedProfile taught_speed_profile(const loc::TaughtPath& path, const std::vector<Eigen::Vector2d>& node_xy,
                                  const std::vector<double>& node_time_s) {
  std::vector<double> station, speed;
  double along = 0;
  for (std::size_t i = 0; i + 1 < node_xy.size() && i + 1 < node_time_s.size(); ++i) {
    const double a = path.locate_near(node_xy[i], along).along_track;
    const double b = path.locate_near(node_xy[i + 1], a).along_track;
    const double dt = node_time_s[i + 1] - node_time_s[i];
    along = a;
    if (dt <= 0 || b <= a) continue;
    station.push_back(a);
    speed.push_back((b - a) / dt);
  }
  return SpeedProfile(std::move(station), std::move(speed));
}

}  // namespace tnr::runtime
