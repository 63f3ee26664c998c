// tnr repeat: localise a repeat pass against a (pruned) topometric map, scan by scan, as the
// robot would (seed 000's assumption: against the node behind the robot).
//   tnr repeat --map pruned.tnrmap --lidar pcap://repeat/lidar.pcap --base candump://repeat/base.candump --out traj.csv
// TRAJ.csv: one row per scan: t, node, localised (0/1), the pose relative to the node
// (x, y, z, roll, pitch, yaw), cross_track (signed, m, left +) and along_track (m) on the
// taught path, then the state and the ICP figures.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>

#include "tnr/base_settings.hpp"
#include "tnr/cli_support.hpp"
#include "tnr/rpy.hpp"
#include "tnr/config/config_file.hpp"
#include "tnr/lidar_settings.hpp"
#include "tnr/map_sources.hpp"
#include "tnr/stop_signals.hpp"
#include "tnr/mapping/map_store.hpp"
#include "tnr/loop_service.hpp"
#include "tnr/repeat_drive.hpp"
#include "tnr/teach_repeat_settings.hpp"

namespace tnr::tools {
namespace {

struct RepeatOptions {
  std::string map, lidar, base, out, config, lidar_config, base_config;
  double speed = 0;
  bool json = false;
  bool drive = false;
  bool keep_partial = false;
  double offset = 0, max_speed = 0, off_path = 0;
  int laps = 1;
};


}  // namespace

const char* const kTrajHeader =
    "t,node,localised,x,y,z,roll,pitch,yaw,cross_track,along_track,state,inlier_ratio,residual,icp_status,"
    "iterations,degeneracy,map_x,map_y,map_yaw,scan_ms,reason\n";

std::size_t format_traj_row(const loc::RepeatStep& r, double ms, char* line, std::size_t size) noexcept {
  const Eigen::Vector3d p = r.T_node_sensor.translation();
  const Eigen::Vector3d a = rpy_of(r.T_node_sensor.linear());
  const Eigen::Vector3d m = r.T_map_sensor.translation();
  const std::string_view state = loc::to_string(r.state), status = loc::to_string(r.icp.status);
  const int n = std::snprintf(line, size, "%.6f,%u,%d,%.5f,%.5f,%.5f,%.6f,%.6f,%.6f,%.5f,%.4f,%.*s,%.4f,%.5f,%.*s,%d,%.3g,%.4f,%.4f,%.6f,%.2f,%.*s\n",
                              r.time_s, r.node_id, r.localised ? 1 : 0, p.x(), p.y(), p.z(), a.x(), a.y(), a.z(),
                              r.track.cross_track, r.track.along_track, static_cast<int>(state.size()), state.data(),
                              r.icp.inlier_ratio, r.icp.residual, static_cast<int>(status.size()), status.data(),
                              r.icp.iterations, r.icp.degeneracy, m.x(), m.y(), rpy_of(r.T_map_sensor.linear()).z(), ms,
                              static_cast<int>(r.reason.size()), r.reason.data());
  return n > 0 && static_cast<std::size_t>(n) < size ? static_cast<std::size_t>(n) : 0;
}

namespace {

// The acquisition ellipsoid the map was pruned for, when the pruner recorded it. A recorded
// value that is not a finite positive number is refused (its key named), never replaced.
std::string ellipsoid_from_map(const mapping::MapMetadata& meta, loc::RepeatConfig& c) {
  std::string error;
  auto get = [&](const char* key, double& v) {
    const auto it = meta.extra.find(key);
    if (it == meta.extra.end() || !error.empty()) return;
    char* end = nullptr;
    const double x = std::strtod(it->second.c_str(), &end);
    if (end == it->second.c_str() || *end != '\0' || !std::isfinite(x) || !(x > 0))
      error = std::string("metadata ") + key + ": not a finite positive number: \"" + it->second + "\"";
    else
      v = x;
  };
  get("prune.x", c.acquire_x_m);
  get("prune.y", c.acquire_y_m);
  get("prune.theta", c.acquire_theta_rad);
  return error;
}

// A replayed scan as `tnr status` shows it (no scan-to-pose latency: the localiser's time).
void publish_repeat_status(const loc::RepeatStep& r, const loc::RepeatCounters& c, double ms, double ms_max,
                           runtime::RunStatus& s) {
  s.state = c.localised == 0 ? runtime::RunState::Acquiring : runtime::RunState::Repeating;
  s.localised = r.localised;
  s.node_index = static_cast<std::uint32_t>(r.node_index);
  s.node_id = r.node_id;
  s.lap = r.lap;
  s.along_track_m = r.track.along_track;
  s.cross_track_m = r.track.cross_track;
  s.inlier_ratio = r.icp.inlier_ratio;
  s.residual_m = r.icp.residual;
  s.scans = c.scans;
  s.localised_scans = c.localised;
  s.scan_to_pose_ms = ms;
  s.scan_to_pose_max_ms = ms_max;
}

int run_repeat(const RepeatOptions& o) {
  const char* name = "repeat";
  // Ctrl-C / SIGTERM: blocked before any thread exists (the node prefetcher, the base reader), so
  // every thread inherits the mask and the request is polled, never delivered as a kill.
  StopSignals signals;
  PassSettings settings;
  try {
    settings = load_pass_settings(o.config, o.lidar_config, o.base_config);
  } catch (const config::ConfigError& e) {
    return fail(name, kExitUsage, e.what());
  }
  TeachRepeatSettings& s = settings.teach_repeat;
  const LidarSettings& lidar = settings.lidar;
  const BaseSettings& base = settings.base;
  mapping::MapReader reader;
  if (const mapping::MapStatus st = reader.open(o.map); !st) return fail(name, kExitUsage, with_path(o.map, st.error));
  // Every node read whole before the first scan: a damaged node found half-way down the route
  // would leave the robot without a map there.
  if (const mapping::MapStatus st = mapping::verify_nodes(reader); !st)
    return fail(name, kExitUsage, with_path(o.map, st.error) + ": refused before the pass");
  if (const std::string why = ellipsoid_from_map(reader.metadata(), s.repeat); !why.empty())
    return fail(name, kExitUsage, o.map + ": " + why);
  // A replay waits for the prefetched next node (deterministic); live, a switch is deferred.
  s.repeat.wait_for_next_node = is_capture_uri(o.lidar) && is_capture_uri(o.base);
  // The sensor rides where it rode when the map was taught.
  Eigen::Isometry3d base_from_sensor;
  base_from_sensor.matrix() = reader.metadata().extrinsic;

  if (o.drive) s.repeat.wait_for_next_node = false;  // live: a switch is deferred, never waited for
  StoreMapSource source(reader);
  const std::size_t capacity = drivers::scan_capacity_for(lidar.assembler);
  const loc::TaughtPath path(mapping::taught_route(reader), reader.metadata().taught_path_spans);
  if (o.laps > 1) {
    // Round and round only where the route's end is its start: the localiser goes from the
    // last node on to node 0, within the acquisition tolerance of what it last saw.
    const double gap_m = path.empty() ? 0.0 : (path.points().back() - path.points().front()).norm();
    if (path.empty() || gap_m > kClosedRouteGapM)
      return fail(name, kExitUsage, "--laps needs a closed route: this map's route ends " + std::to_string(gap_m) +
                                        " m from its start (at most " + std::to_string(kClosedRouteGapM) + " m)");
    s.repeat.closed_route = true;
  }
  loc::RepeatLocaliser localiser(s.repeat, s.icp.icp, s.local_map, s.elevation, base_from_sensor, capacity, source, path);
  std::string error;
  if (!localiser.start(error)) return fail(name, kExitUsage, o.map + ": " + error);
  if (o.drive) {
    DriveRequest d;
    d.lidar = o.lidar;
    d.base = o.base;
    d.out = o.out;
    d.map = o.map;
    d.offset_m = o.offset;
    d.max_speed_m_s = o.max_speed;
    d.off_path_m = o.off_path;
    d.laps = o.laps;
    d.json = o.json;
    d.stop = [&signals] { return signals.requested(); };
    return run_repeat_drive(d, settings, reader, localiser, path, base_from_sensor);
  }

  std::ofstream csv(o.out);
  if (!csv) return fail(name, kExitRuntime, "cannot write " + o.out);
  csv << kTrajHeader;
  double ms_sum = 0, ms_max = 0, cross_abs_sum = 0;
  std::uint64_t rows = 0;
  // Ctrl-C / SIGTERM end the pass cleanly: TRAJ.csv keeps every row so far.
  const PassOptions pass_options{s.odometry_buffer, o.speed, [&signals] { return signals.requested(); }};
  const auto wall0 = std::chrono::steady_clock::now();
  LoopService service("repeat");
  runtime::RunStatus status;
  status.nodes = reader.nodes().size();
  const PassResult pass = run_pass(o.lidar, lidar, o.base, base, pass_options,
                                   [&](const fw::Scan& scan, const loc::OdometryTrack& odometry) {
    const auto t0 = std::chrono::steady_clock::now();
    const loc::RepeatStep r = localiser.on_scan(scan, odometry);
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    ms_sum += ms;
    ms_max = std::max(ms_max, ms);
    ++rows;
    if (r.localised) cross_abs_sum += std::abs(r.track.cross_track);
    publish_repeat_status(r, localiser.counters(), ms, ms_max, status);
    service.publish(status);
    char line[512];
    csv.write(line, static_cast<std::streamsize>(format_traj_row(r, ms, line, sizeof line)));
  });
  status.state = runtime::RunState::Finished;
  service.publish(status);
  if (!pass.error.empty() && pass.lidar.source.data_packets == 0)
    return fail(name, pass.bad_input ? kExitUsage : kExitRuntime, pass.error);
  csv.close();
  if (!csv) return fail(name, kExitRuntime, "cannot write " + o.out);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  const loc::RepeatCounters& c = localiser.counters();
  const double share = c.scans ? static_cast<double>(c.localised) / static_cast<double>(c.scans) : 0.0;
  if (o.json) {
    nlohmann::json j = {{"out", o.out},
                        {"map", o.map},
                        {"complete", pass.complete()},
                        {"incomplete", pass.incomplete},
                        {"scans", c.scans},
                        {"localised", c.localised},
                        {"rejected", c.rejected},
                        {"lost", c.lost},
                        {"localised_fraction", share},
                        {"node_switches", c.node_switches},
                        {"switches_deferred", c.switches_deferred},
                        {"load_failures", c.load_failures},
                        {"nodes", reader.nodes().size()},
                        {"mean_abs_cross_track_m", c.localised ? cross_abs_sum / static_cast<double>(c.localised) : 0.0},
                        {"scan_ms_mean", rows ? ms_sum / static_cast<double>(rows) : 0.0},
                        {"scan_ms_max", ms_max},
                        {"skipped", pass.scans_without_odometry},
                        {"base_faults", fault_names(pass.base_faults)},
                        {"base_malformed_lines", pass.base_malformed_lines},
                        {"seconds", seconds},
                        {"stopped", pass.stopped},
                        {"lidar", to_json(pass.lidar)},
                        {"warning", pass.error}};
    print_json(j, 2);
  } else {
    std::printf("tnr repeat: %llu scans, %.1f %% localised (%llu rejected, %llu lost), %llu node switches over %zu nodes; %.1f ms per scan (max %.1f) -> %s\n",
                static_cast<unsigned long long>(c.scans), 100 * share, static_cast<unsigned long long>(c.rejected),
                static_cast<unsigned long long>(c.lost), static_cast<unsigned long long>(c.node_switches),
                reader.nodes().size(), rows ? ms_sum / static_cast<double>(rows) : 0.0, ms_max, o.out.c_str());
    if (pass.stopped && pass.complete()) std::printf("stopped by a signal\n");
    if (!pass.error.empty() && pass.complete()) std::printf("warning: %s\n", pass.error.c_str());
  }
  if (c.load_failures > 0)
    warn(name, std::to_string(c.load_failures) + " node loads failed during the pass (the localiser stayed on its node)");
  warn_pass_inputs(name, pass);
  if (pass.complete()) return kExitOk;
  const std::string ended = "the pass ended early: " + pass.incomplete + "; " + o.out + " holds the " +
                            std::to_string(rows) + " scans up to there";
  if (!o.keep_partial) return fail(name, kExitRuntime, ended);
  warn(name, ended + " (--keep-partial)");
  return kExitOk;
}

}  // namespace

void add_repeat_command(CLI::App& root, CommandList& commands) {
  auto o = std::make_shared<RepeatOptions>();
  CLI::App* app = root.add_subcommand("repeat", "Repeat pass: localise each scan against a topometric map, write the trajectory");
  app->add_option("--map", o->map, "The (pruned) map to localise against")->required();
  app->add_option("--lidar", o->lidar, "Lidar source: pcap://FILE (or a .pcap path) or udp://HOST:PORT")->required();
  app->add_option("--base", o->base, "Base source: candump://FILE (or a log path), can://IFACE, slcan+udp://HOST:PORT or sim://")->required();
  app->add_option("--out", o->out, "TRAJ.csv: one row per scan")->required();
  app->add_option("--config", o->config, "Teach/repeat settings (default: the shipped teach_repeat.yaml)");
  app->add_option("--lidar-config", o->lidar_config, "HDL-32E settings (default: the shipped hdl32e.yaml)");
  app->add_option("--base-config", o->base_config, "Base settings (default: the shipped husky_a300.yaml)");
  app->add_option("--speed", o->speed, "Capture replay speed: 0 = as fast as possible, 1 = recorded pace (live sources ignore it)")
      ->check(CLI::Range(0.0, 1000.0));
  app->add_flag("--json", o->json, "Print the summary as one JSON object");
  app->add_flag("--keep-partial", o->keep_partial,
                "Exit 0 for a pass that ended early (a damaged or cut capture, the odometry lost, a replay stopped "
                "by a signal): TRAJ.csv holds its scans either way, the reason goes to stderr");
  app->add_flag("--drive", o->drive,
                "Closed loop: drive the taught path (live sources: udp:// lidar, can:// or slcan+udp:// base); exit 0 "
                "only when the route was completed");
  app->add_option("--offset", o->offset, "--drive: lateral offset from the taught path, m (positive left)")
      ->check(CLI::Range(-3.0, 3.0));
  app->add_option("--max-speed", o->max_speed, "--drive: speed cap, m/s (default: the config's drive.tracker.max_speed)")
      ->check(CLI::Range(0.05, 2.0));
  app->add_option("--off-path", o->off_path,
                  "--drive: stop when farther than this from the taught path, m (default: the map's prune y semi-axis)")
      ->check(CLI::Range(0.05, 10.0));
  app->add_option("--laps", o->laps, "--drive: round a closed route (its end within 1 m of its start) this many times")
      ->check(CLI::Range(1, 10000));
  commands.push_back({app, [o] {
    if (!o->drive && (o->offset != 0 || o->max_speed != 0 || o->off_path != 0 || o->laps != 1))
      return fail("repeat", kExitUsage, "--offset, --max-speed, --off-path and --laps need --drive");
    return run_repeat(*o);
  }});
}

}  // namespace tnr::tools
