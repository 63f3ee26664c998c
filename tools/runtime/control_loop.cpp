#include "runtime/control_loop.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "runtime/alloc_probe.hpp"
#include "tnr/drivers/base_kinematics.hpp"

namespace tnr::runtime {
namespace {

double utc_now_s() noexcept {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

}  // namespace

ControlLoop::ControlLoop(const DriveConfig& config, drivers::CanBus& bus, const drivers::BaseDriverConfig& base,
                         const PathTracker& tracker, SafetyMonitor& safety, ControlShared& shared,
                         std::span<const NodeCorridor> corridors)
    : config_(config), bus_(bus), driver_(base), tracker_(tracker), safety_(safety), shared_(shared), corridors_(corridors) {}

ControlLoop::~ControlLoop() { join(); }

void ControlLoop::start() { thread_ = std::thread([this] { run(); }); }

void ControlLoop::join() {
  quit_.store(true, std::memory_order_release);
  if (thread_.joinable()) thread_.join();
}

void ControlLoop::run() noexcept {
  using Clock = std::chrono::steady_clock;
  const auto period = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / config_.control_hz));
  const auto steady0 = Clock::now();
  const double utc0 = utc_now_s();
  const auto now_of = [&](Clock::time_point t) { return utc0 + std::chrono::duration<double>(t - steady0).count(); };
  started_s_ = report_.started_s = utc0;
  auto deadline = steady0;
  std::uint64_t allocations_at_start = 0;
  double quit_since_s = -1;
  for (std::uint64_t k = 0;; ++k) {
    const auto woke = Clock::now();
    if (k > 0) report_.period_jitter_ms.add(std::abs(std::chrono::duration<double, std::milli>(woke - deadline).count()));
    const double now = now_of(woke);
    ++report_.ticks;
    if (quit_.load(std::memory_order_acquire) && quit_since_s < 0) {
      shared_.operator_stop.store(true, std::memory_order_release);
      quit_since_s = now;
    }
    tick(now);
    // The first period sets up (the first frames, the first odometry): counted from the second.
    if (k == 0) allocations_at_start = thread_allocations();
    if (finished_.load(std::memory_order_relaxed)) break;
    // Asked to end: the base is stopped by the operator rule, held at zero for a few periods.
    if (quit_since_s >= 0 && now - quit_since_s > 0.1) break;
    deadline += period;
    const auto late = Clock::now();
    if (late > deadline + 5 * period) deadline = late;  // a stall: do not burst to catch up
    // Until the next period, a new pose is acted on within a millisecond (docs/DESIGN.md: a command
    // on the bus < 5 ms after its scan's pose), not up to a period later.
    while (Clock::now() + kPosePoll < deadline) {
      std::this_thread::sleep_for(kPosePoll);
      if (shared_.perception.version() != pose_version_ && !finished_.load(std::memory_order_relaxed)) {
        ++report_.pose_ticks;
        tick(now_of(Clock::now()));
      }
    }
    std::this_thread::sleep_until(deadline);
  }
  report_.allocations_counted = can_count_allocations();
  report_.allocations_after_start = thread_allocations() - allocations_at_start;
  report_.ended_s = now_of(Clock::now());
  report_.frames_in = bus_.counters().frames_in;
  finished_.store(true, std::memory_order_release);
}

void ControlLoop::read_bus(double now_s) noexcept {
  drivers::TimedFrame f;
  // Bounded: a flooded bus cannot hold the loop (four Lynx nodes send ~45 frames per period).
  for (int i = 0; i < 512; ++i) {
    if (bus_.read(f, std::chrono::milliseconds(0)) != drivers::CanReadStatus::Frame) break;
    driver_.on_frame(f.frame, std::min(f.stamp_s, now_s));
  }
  const drivers::WheelOdometry& odo = driver_.odometry();
  if (odo.updates() != odometry_updates_) {
    odometry_updates_ = odo.updates();
    const loc::OdometrySample s{odo.stamp_s(), odo.pose().x, odo.pose().y, odo.pose().yaw};
    if (!shared_.odometry.push(s)) ++report_.odometry_dropped;
    if (have_last_) report_.distance_m += std::hypot(s.x - last_x_, s.y - last_y_);
    last_x_ = s.x;
    last_y_ = s.y;
    have_last_ = true;
  }
}

bool ControlLoop::pose_now(const PerceptionOutput& p, double& x, double& y, double& yaw) const noexcept {
  if (!p.have_pose) return false;
  // T_map_base(now) = T_map_base(scan) * T_odom_base(scan)^-1 * T_odom_base(now), in the plane.
  const drivers::Pose2& o = driver_.odometry().pose();
  const double c0 = std::cos(p.odom_yaw_rad), s0 = std::sin(p.odom_yaw_rad);
  const double dx = o.x - p.odom_x_m, dy = o.y - p.odom_y_m;
  const double fx = c0 * dx + s0 * dy, fy = -s0 * dx + c0 * dy;  // the motion in the scan's base frame
  const double c = std::cos(p.map_yaw_rad), s = std::sin(p.map_yaw_rad);
  x = p.map_x_m + c * fx - s * fy;
  y = p.map_y_m + s * fx + c * fy;
  yaw = std::remainder(p.map_yaw_rad + (o.yaw - p.odom_yaw_rad), 2.0 * M_PI);
  return true;
}

void ControlLoop::write_demands(double now_s) noexcept {
  const std::size_t n = driver_.tick(now_s, out_);
  for (std::size_t i = 0; i < n; ++i)
    if (!bus_.write(out_[i])) ++report_.write_failures;
  if (n > 0 && pose_pending_) {
    report_.pose_to_demand_ms.add((utc_now_s() - pose_published_s_) * 1000.0);
    pose_pending_ = false;
  }
}

void ControlLoop::tick(double now) noexcept {
  read_bus(now);
  const drivers::BaseStatus& st = driver_.status();
  const bool all_seen = std::all_of(st.nodes.begin(), st.nodes.end(), [](const drivers::NodeStatus& n) { return n.seen; });
  // The base runs once every controller has reported; after a fault only a person resumes it.
  if (!running_ && all_seen && st.state == drivers::BaseState::Stopped && st.faults == drivers::kFaultNone &&
      !safety_.latched())
    running_ = driver_.resume(now) == drivers::ResumeStatus::Running;
  report_.base_faults |= st.faults;

  PerceptionOutput p;
  const std::uint64_t version = shared_.perception.read(p);
  if (version != pose_version_) {
    pose_version_ = version;
    pose_pending_ = true;
    pose_published_s_ = p.published_s;
  }
  acquired_ = acquired_ || (version > 0 && p.have_pose && p.localised);

  double x = 0, y = 0, yaw = 0;
  TrackerCommand cmd;
  const bool have_pose = acquired_ && pose_now(p, x, y, yaw);
  if (p.lap != lap_) {  // round a closed route's seam: the along-track starts over
    lap_ = p.lap;
    along_hint_m_ = p.along_track_m;
    report_.laps_completed = std::min<std::uint32_t>(lap_, static_cast<std::uint32_t>(config_.laps));
  }
  if (have_pose) {
    cmd = tracker_.step({x, y}, yaw, p.node_index, along_hint_m_, config_.laps - 1 - static_cast<int>(lap_));
    along_hint_m_ = cmd.track.along_track;
  }
  // The measured speed: the wheels' mean (what the base does, not what was asked).
  double v_meas = 0, w_meas = 0;
  drivers::body_twist_from(0.5 * (st.nodes[0].speed_rad_s + st.nodes[1].speed_rad_s),
                           0.5 * (st.nodes[2].speed_rad_s + st.nodes[3].speed_rad_s), driver_.config().geometry, v_meas,
                           w_meas);

  SafetyInputs in;
  in.now_s = now;
  in.lost = p.lost;
  in.last_lidar_packet_s = shared_.last_lidar_packet_s.load(std::memory_order_acquire);
  in.base_fault = st.state == drivers::BaseState::Fault;
  in.cross_track_m = have_pose ? cmd.track.cross_track : 0.0;
  if (p.node_index < corridors_.size()) {
    in.off_path_left_m = corridors_[p.node_index].left_m;
    in.off_path_right_m = corridors_[p.node_index].right_m;
  }
  // The obstacle was measured at the scan: the robot has come closer since.
  in.obstacle_distance_m = p.obstacle_distance_m - std::max(0.0, cmd.track.along_track - p.along_track_m);
  in.speed_m_s = v_meas;
  in.planned_speed_m_s = cmd.v_m_s;
  in.operator_stop = shared_.operator_stop.load(std::memory_order_acquire);
  bool may_drive = false;
  if (acquired_) may_drive = safety_.update(in);
  else if (in.base_fault || in.operator_stop) safety_.update(in);  // latches: the run ends unmoved

  // The last lap ends at the route's end; a localiser past the seam once more is past it too.
  completed_ = completed_ || (acquired_ && (cmd.completed || static_cast<int>(lap_) >= config_.laps));
  const bool drive = acquired_ && may_drive && !completed_ && running_;
  if (drive) {
    const drivers::BaseLimits& lim = driver_.config().limits;
    const double v = std::clamp(cmd.v_m_s, -lim.max_v_m_s, lim.max_v_m_s);
    const double w = std::clamp(cmd.w_rad_s, -lim.max_w_rad_s, lim.max_w_rad_s);
    if (st.state == drivers::BaseState::Stopped) driver_.resume(now);
    driver_.command(v, w, now);
    if (report_.first_drive_s < 0) report_.first_drive_s = now;
  } else {
    // A stop is zero at once (the driver's stop is not ramped), held by fresh zero commands.
    if (st.state == drivers::BaseState::Running) driver_.stop();
    driver_.command(0.0, 0.0, now);
  }
  write_demands(now);

  // The end of the run.
  const bool at_rest = std::abs(v_meas) < 0.02 && std::abs(w_meas) < 0.05;
  if (completed_) {
    if (completed_since_s_ < 0) completed_since_s_ = now;
    if (at_rest && now - completed_since_s_ > 0.5) {
      report_.completed = true;
      report_.laps_completed = static_cast<std::uint32_t>(config_.laps);
      finished_.store(true, std::memory_order_release);
    }
  }
  if (safety_.latched() && (at_rest || safety_.stopped_for_s(now) > 1.0)) finished_.store(true, std::memory_order_release);
  if (acquired_ && safety_.stopped_for_s(now) > config_.give_up_after_s) {
    report_.gave_up = true;
    finished_.store(true, std::memory_order_release);
  }
  if (!acquired_ && now - started_s_ > config_.acquire_timeout_s) {
    report_.never_localised = true;
    finished_.store(true, std::memory_order_release);
  }

  ControlStatus s;
  s.now_s = now;
  s.acquired = acquired_;
  s.driving = drive;
  s.completed = completed_;
  s.finished = finished_.load(std::memory_order_relaxed);
  s.causes = safety_.causes();
  s.node_index = p.node_index;
  s.lap = lap_;
  s.along_track_m = cmd.track.along_track;
  s.cross_track_m = cmd.track.cross_track;
  s.lateral_error_m = cmd.lateral_error_m;
  s.v_cmd_m_s = driver_.demanded_v();
  s.w_cmd_rad_s = driver_.demanded_w();
  s.speed_m_s = v_meas;
  s.distance_m = report_.distance_m;
  s.obstacle_distance_m = in.obstacle_distance_m;
  s.obstacle_x_m = p.obstacle_x_m;
  s.obstacle_y_m = p.obstacle_y_m;
  s.stops = safety_.stops().size();
  if (!safety_.stops().empty()) s.last_stop_reason = static_cast<std::uint32_t>(safety_.stops().back().reason);
  s.ticks = report_.ticks + report_.pose_ticks;
  shared_.status.publish(s);
}

}  // namespace tnr::runtime
