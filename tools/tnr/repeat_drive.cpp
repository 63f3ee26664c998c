// tnr repeat --drive: the robot drives its taught route (the onboard runtime, tools/runtime/).
#include "tnr/repeat_drive.hpp"

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <condition_variable>
#include <iostream>
#include <mutex>
#include <thread>

#include <nlohmann/json.hpp>

#include "runtime/closed_loop_repeat.hpp"
#include "runtime/service_notifier.hpp"
#include "runtime/status_server.hpp"
#include "tnr/base_bus.hpp"
#include "tnr/cli_support.hpp"
#include "tnr/localisation/background_thread.hpp"

namespace tnr::tools {
namespace {

// One progress line per second on stderr (node, along-track, speed, state), from its own
// background thread: the runtime threads never print. Under systemd (INVOCATION_ID set: stderr
// is the journal) a line only when the state or the stop causes change, or a lap ends: one
// line per event, not a line a second.
class ProgressLine {
 public:
  ProgressLine(const runtime::LatestSlot<runtime::ControlStatus>& status, int laps)
      : status_(status), laps_(laps), events_only_(std::getenv("INVOCATION_ID") != nullptr), thread_([this] { run(); }) {}
  ~ProgressLine() {
    {
      std::lock_guard lock(mutex_);
      quit_ = true;
    }
    wake_.notify_all();
    thread_.join();
  }

 private:
  void run() {
    loc::run_as_background_thread();
    std::unique_lock lock(mutex_);
    while (!wake_.wait_for(lock, std::chrono::seconds(1), [this] { return quit_; })) {
      runtime::ControlStatus s;
      if (status_.read(s) == 0) continue;
      const char* state = s.completed ? "completed" : s.driving ? "driving" : s.acquired ? "stopped" : "acquiring";
      const std::uint64_t event = (static_cast<std::uint64_t>(s.causes) << 40) ^ (std::uint64_t{s.lap} << 8) ^
                                  (s.completed ? 4u : 0u) ^ (s.driving ? 2u : 0u) ^ (s.acquired ? 1u : 0u);
      if (events_only_ && event == last_event_) continue;
      last_event_ = event;
      std::string causes;
      for (std::size_t r = 0; r < runtime::kStopReasonCount; ++r)
        if (s.causes & (1u << r)) causes += std::string(causes.empty() ? " (" : ",") + to_string(static_cast<runtime::StopReason>(r));
      if (!causes.empty()) causes += ")";
      if (s.obstacle_distance_m < 100) {
        char ob[96];
        std::snprintf(ob, sizeof ob, ", obstacle %.2f m ahead at (%.2f, %.2f)", s.obstacle_distance_m, s.obstacle_x_m, s.obstacle_y_m);
        causes += ob;
      }
      if (laps_ > 1) causes += ", lap " + std::to_string(std::min<int>(static_cast<int>(s.lap) + 1, laps_)) + "/" + std::to_string(laps_);
      std::fprintf(stderr, "tnr repeat: node %u, along %.2f m, cross %+.3f m, %.2f m/s, %s%s\n", s.node_index,
                   s.along_track_m, s.cross_track_m, s.speed_m_s, state, causes.c_str());
    }
  }
  const runtime::LatestSlot<runtime::ControlStatus>& status_;
  int laps_;
  bool events_only_;
  std::uint64_t last_event_ = ~std::uint64_t{0};
  std::mutex mutex_;
  std::condition_variable wake_;
  bool quit_ = false;
  std::thread thread_;
};

double utc_now_s() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

// What `tnr status` sees of a drive: the control loop's and perception's latest, read here on
// the status server's thread (both slots take any number of readers).
runtime::RunStatus drive_status(const runtime::ControlShared& shared, double started_utc_s, std::size_t nodes) {
  runtime::RunStatus s;
  s.started_utc_s = started_utc_s;
  s.nodes = nodes;
  runtime::ControlStatus c;
  runtime::PerceptionOutput p;
  if (shared.perception.read(p) > 0) {
    s.localised = p.localised;
    s.node_index = p.node_index;
    s.node_id = p.node_id;
    s.lap = p.lap;
    s.inlier_ratio = p.inlier_ratio;
    s.residual_m = p.residual_m;
    s.scans = p.scans;
    s.localised_scans = p.localised_scans;
    s.scan_to_pose_ms = (p.published_s - p.scan_time_s) * 1000.0;
    s.scan_to_pose_max_ms = p.scan_to_pose_max_ms;
    s.updated_utc_s = p.published_s;
  }
  if (shared.status.read(c) == 0) return s;
  using runtime::RunState;
  s.state = c.completed ? RunState::Completed
            : c.finished ? RunState::Finished
            : !c.acquired ? RunState::Acquiring
            : c.driving  ? RunState::Repeating
                         : RunState::Stopped;
  s.driving = c.driving;
  s.causes = c.causes;
  s.last_stop_reason = c.last_stop_reason;
  s.along_track_m = c.along_track_m;
  s.cross_track_m = c.cross_track_m;
  s.speed_m_s = c.speed_m_s;
  s.distance_m = c.distance_m;
  s.stops = c.stops;
  s.updated_utc_s = std::max(s.updated_utc_s, c.now_s);
  return s;
}

// The service side of a drive: the status socket and systemd's READY / WATCHDOG.
struct DriveService {
  std::unique_ptr<runtime::StatusServer> status;
  std::unique_ptr<runtime::ServiceNotifier> notifier;
  DriveService(const runtime::ControlShared& shared, std::size_t nodes, const std::string& map) {
    const double started = utc_now_s();
    if (const std::string path = runtime::default_status_socket(); !path.empty()) {
      std::string error;
      status = runtime::StatusServer::open(path, [&shared, started, nodes] { return drive_status(shared, started, nodes); }, error);
      if (!status) std::fprintf(stderr, "tnr repeat: %s\n", error.c_str());
    }
    runtime::ServiceHooks hooks;
    // Ready: the map is loaded (before this), the lidar has given a scan and the control loop runs.
    hooks.ready = [&shared] { return shared.perception.version() > 0 && shared.status.version() > 0; };
    // Healthy: the control loop ticked within 0.2 s and perception's loop went round within 0.5 s.
    hooks.healthy = [&shared] {
      runtime::ControlStatus c;
      const double now = utc_now_s();
      return shared.status.read(c) > 0 && now - c.now_s < 0.2 &&
             now - shared.perception_alive_s.load(std::memory_order_acquire) < 0.5;
    };
    hooks.status = [&shared, started, nodes, map] {
      const runtime::RunStatus s = drive_status(shared, started, nodes);
      char line[160];
      std::snprintf(line, sizeof line, "%s %s: node %u, along %.1f m, %llu stops", std::string(to_string(s.state)).c_str(),
                    map.c_str(), s.node_index, s.along_track_m, static_cast<unsigned long long>(s.stops));
      return std::string(line);
    };
    notifier = std::make_unique<runtime::ServiceNotifier>(std::move(hooks));
  }
};

double map_off_path(const DriveRequest& r, const PassSettings& s) {
  if (r.off_path_m > 0) return r.off_path_m;
  if (s.teach_repeat.drive.safety.off_path_m > 0) return s.teach_repeat.drive.safety.off_path_m;
  return s.teach_repeat.repeat.acquire_y_m;  // the map's prune y semi-axis when it recorded one
}

// The map's envelope by node index (seed 001), when it holds one and no tolerance was set by
// hand (--off-path, drive.safety.off_path): each side at least envelope.min_corridor, so that a
// node whose prediction is poor on the path itself stops the robot only by the localiser's own
// rules (lost), not at once for the tracker's centimetres. Nodes it does not name: `uniform_m`.
std::vector<runtime::NodeCorridor> map_corridors(const DriveRequest& r, const PassSettings& s,
                                                 const mapping::MapReader& reader, double uniform_m) {
  const auto& stored = reader.metadata().corridors;
  if (r.off_path_m > 0 || s.teach_repeat.drive.safety.off_path_m > 0 || stored.empty()) return {};
  std::vector<runtime::NodeCorridor> table(reader.nodes().size(), {uniform_m, uniform_m});
  const double floor_m = s.teach_repeat.envelope.min_corridor_m;
  for (const mapping::NodeCorridor& c : stored)
    if (const mapping::NodeInfo* n = reader.find(c.node))
      table[static_cast<std::size_t>(n - reader.nodes().data())] = {std::max(c.left_m, floor_m), std::max(c.right_m, floor_m)};
  return table;
}

runtime::SpeedProfile profile_of(const mapping::MapReader& reader, const loc::TaughtPath& path) {
  std::vector<Eigen::Vector2d> xy;
  std::vector<double> t;
  for (const mapping::NodeInfo& n : reader.nodes()) {
    xy.emplace_back(n.pose.translation().head<2>());
    t.push_back(n.time_s);
  }
  return runtime::taught_speed_profile(path, xy, t);
}

nlohmann::json to_json(const runtime::ClosedLoopResult& r, const loc::RepeatCounters& c, const DriveRequest& q,
                       double off_path_m) {
  nlohmann::json stops = nlohmann::json::array();
  for (const runtime::StopRecord& s : r.stops) {
    nlohmann::json causes = nlohmann::json::array();
    for (std::size_t k = 0; k < runtime::kStopReasonCount; ++k)
      if (s.causes & (1u << k)) causes.push_back(to_string(static_cast<runtime::StopReason>(k)));
    stops.push_back({{"t", s.t_s}, {"reason", to_string(s.reason)}, {"duration_s", s.duration_s}, {"causes", causes}});
  }
  const runtime::ControlReport& k = r.control;
  if (k.never_localised)
    stops.push_back({{"t", k.started_s}, {"reason", "lost"}, {"duration_s", k.ended_s - k.started_s}, {"causes", {"lost"}}});
  const bool counted = k.allocations_counted;
  return {{"out", q.out},
          {"completed", k.completed},
          {"distance_m", k.distance_m},
          {"laps", q.laps},
          {"laps_completed", k.laps_completed},
          {"laps_localiser", c.laps},
          {"stops", stops},
          {"never_localised", k.never_localised},
          {"gave_up", k.gave_up},
          {"offset_m", q.offset_m},
          {"off_path_m", off_path_m},
          {"scans", c.scans},
          {"localised", c.localised},
          {"rejected", c.rejected},
          {"lost", c.lost},
          {"localised_fraction", c.scans ? static_cast<double>(c.localised) / static_cast<double>(c.scans) : 0.0},
          {"node_switches", c.node_switches},
          {"switches_deferred", c.switches_deferred},
          {"load_failures", c.load_failures},
          {"scan_to_pose_ms_p50", r.scan_to_pose_ms.quantile_ms(0.5)},
          {"scan_to_pose_ms_p99", r.scan_to_pose_ms.quantile_ms(0.99)},
          {"scan_to_pose_ms_max", r.scan_to_pose_ms.max_ms()},
          {"scan_queue_ms_p99", r.scan_queue_ms.quantile_ms(0.99)},
          {"odometry_wait_ms_p99", r.odometry_wait_ms.quantile_ms(0.99)},
          {"localise_ms_p50", r.localise_ms.quantile_ms(0.5)},
          {"localise_ms_p99", r.localise_ms.quantile_ms(0.99)},
          {"obstacle_ms_p99", r.obstacle_ms.quantile_ms(0.99)},
          {"pose_to_demand_ms_p50", k.pose_to_demand_ms.quantile_ms(0.5)},
          {"pose_to_demand_ms_p99", k.pose_to_demand_ms.quantile_ms(0.99)},
          {"pose_to_demand_ms_max", k.pose_to_demand_ms.max_ms()},
          {"control_jitter_ms_p99", k.period_jitter_ms.quantile_ms(0.99)},
          {"control_jitter_ms_max", k.period_jitter_ms.max_ms()},
          {"command_hz", r.command_hz},
          {"pose_ticks", k.pose_ticks},
          {"allocations_after_start", counted ? nlohmann::json(k.allocations_after_start + r.perception_allocations_after_start)
                                              : nlohmann::json(nullptr)},
          {"allocations_control", k.allocations_after_start},
          {"allocations_perception", r.perception_allocations_after_start},
          {"odometry_dropped", k.odometry_dropped},
          {"bus_write_failures", k.write_failures},
          {"scans_without_odometry", r.scans_without_odometry},
          {"seconds", k.ended_s - k.started_s},
          {"stopped", r.stopped},
          {"error", r.error}};
}

}  // namespace

int run_repeat_drive(const DriveRequest& q, PassSettings& settings, mapping::MapReader& reader,
                     loc::RepeatLocaliser& localiser, const loc::TaughtPath& path, const Eigen::Isometry3d& base_from_sensor) {
  const char* name = "repeat";
  if (is_capture_uri(q.lidar) || is_capture_uri(q.base))
    return fail(name, kExitUsage, "--drive needs live sources (udp:// lidar; can://, slcan+udp:// or sim:// base): a recording cannot be driven");
  if (path.empty()) return fail(name, kExitUsage, "the map holds no taught path to drive");
  const double off_path_m = map_off_path(q, settings);
  std::vector<runtime::NodeCorridor> corridors = map_corridors(q, settings, reader, off_path_m);
  if (corridors.empty() && std::abs(q.offset_m) >= off_path_m)
    return fail(name, kExitUsage, "--offset " + std::to_string(q.offset_m) + " m is beyond the off-path stop (" +
                                      std::to_string(off_path_m) + " m; --off-path sets it)");
  drivers::CanOpenResult bus = open_base_bus(q.base, settings.base, 0);
  if (!bus.bus) return fail(name, bus.bad_input ? kExitUsage : kExitRuntime, bus.error);
  std::FILE* csv = std::fopen(q.out.c_str(), "w");
  if (!csv) return fail(name, kExitRuntime, "cannot write " + q.out);
  static char csv_buffer[1 << 16];  // rows are buffered here: no allocation while driving
  std::setvbuf(csv, csv_buffer, _IOFBF, sizeof csv_buffer);
  std::fputs(kTrajHeader, csv);

  runtime::ClosedLoopOptions options;
  options.drive = settings.teach_repeat.drive;
  options.drive.laps = q.laps;
  if (q.max_speed_m_s > 0) options.drive.tracker.max_speed_m_s = std::min(options.drive.tracker.max_speed_m_s, q.max_speed_m_s);
  options.offset_m = q.offset_m;
  options.off_path_m = off_path_m;
  std::size_t offset_narrowed = 0;  // nodes where the envelope keeps the tracker nearer the path
  const double margin = settings.teach_repeat.envelope.tracker_margin_m;
  for (const runtime::NodeCorridor& c : corridors) offset_narrowed += runtime::reference_offset(c, q.offset_m, margin) != q.offset_m;
  options.corridors = std::move(corridors);
  options.tracker_margin_m = margin;
  options.robot_height_m = settings.teach_repeat.elevation.robot_height_m;
  options.odometry_capacity = settings.teach_repeat.odometry_buffer;
  runtime::ClosedLoopRepeat loop(options, localiser, path, profile_of(reader, path), base_from_sensor);
  bool write_ok = true;
  runtime::ClosedLoopResult result;
  {
    ProgressLine progress(loop.shared().status, q.laps);
    const DriveService service(loop.shared(), reader.nodes().size(), q.map);
    result = loop.run(q.lidar, settings.lidar, *bus.bus, settings.base.driver, q.stop,
                      [&](const loc::RepeatStep& step, const runtime::PerceptionOutput&) {
                        char line[512];
                        const std::size_t n = format_traj_row(step, 0.0, line, sizeof line);
                        write_ok = std::fwrite(line, 1, n, csv) == n && write_ok;
                      });
  }
  write_ok = std::fclose(csv) == 0 && write_ok;
  if (!result.error.empty() && result.scans == 0 && result.bad_input) return fail(name, kExitUsage, result.error);
  if (!write_ok) return fail(name, kExitRuntime, "cannot write " + q.out);
  const runtime::ControlReport& k = result.control;
  for (const runtime::StopRecord& s : result.stops)
    std::fprintf(stderr, "tnr repeat: stop at %.3f (%s) for %.2f s\n", s.t_s, to_string(s.reason), s.duration_s);
  if (q.json) {
    nlohmann::json j = to_json(result, localiser.counters(), q, off_path_m);
    j["envelope_corridors"] = options.corridors.size();  // 0: the map's tolerance either side
    j["offset_narrowed_nodes"] = offset_narrowed;
    print_json(j, 2);
  }
  else
    std::printf("tnr repeat --drive: %s, %.1f m driven, %zu stops, %llu scans (%llu localised); scan->pose p99 %.1f ms, %.1f Hz commands -> %s\n",
                k.completed ? "route completed" : k.never_localised ? "never localised (not driven)" : "route NOT completed",
                k.distance_m, result.stops.size(), static_cast<unsigned long long>(localiser.counters().scans),
                static_cast<unsigned long long>(localiser.counters().localised), result.scan_to_pose_ms.quantile_ms(0.99),
                result.command_hz, q.out.c_str());
  if (!result.error.empty()) std::fprintf(stderr, "tnr repeat: %s\n", result.error.c_str());
  return k.completed ? kExitOk : kExitRuntime;
}

}  // namespace tnr::tools
