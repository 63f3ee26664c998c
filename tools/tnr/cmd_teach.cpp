// tnr teach: a teach pass becomes a dense topometric map (seed 000, Section II).
//   tnr teach --lidar pcap://teach/lidar.pcap --base candump://teach/base.candump --out dense.tnrmap
// Scans are de-skewed by the wheel odometry and registered by ICP against the current node
// with the odometry as prior; a node every 0.2 m or 5 deg (config/teach_repeat.yaml).
#include <chrono>
#include <cstdio>
#include <ctime>
#include <iostream>
#include <memory>

#include "tnr/base_settings.hpp"
#include "tnr/cli_support.hpp"
#include "tnr/config/config_file.hpp"
#include "tnr/lidar_settings.hpp"
#include "tnr/localisation/teach_mapper.hpp"
#include "tnr/map_sources.hpp"
#include "tnr/mapping/map_store.hpp"
#include "tnr/loop_service.hpp"
#include "tnr/stop_signals.hpp"
#include "tnr/teach_repeat_settings.hpp"

namespace tnr::tools {
namespace {

struct TeachOptions {
  std::string lidar, base, out, config, lidar_config, base_config;
  double speed = 0;
  bool json = false;
  bool keep_partial = false;
};

std::string utc_now_iso8601() {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

int run_teach(const TeachOptions& o) {
  const char* name = "teach";
  // Ctrl-C / SIGTERM: blocked before any thread exists (the node prefetcher, the base reader), so
  // every thread inherits the mask and the request is polled, never delivered as a kill.
  StopSignals signals;
  PassSettings settings;
  try {
    settings = load_pass_settings(o.config, o.lidar_config, o.base_config);
  } catch (const config::ConfigError& e) {
    return fail(name, kExitUsage, e.what());
  }
  const TeachRepeatSettings& s = settings.teach_repeat;
  const LidarSettings& lidar = settings.lidar;
  const BaseSettings& base = settings.base;
  const Eigen::Isometry3d base_from_sensor = extrinsic_transform(base.lidar_extrinsic);

  mapping::MapMetadata meta;
  meta.extrinsic = base_from_sensor.matrix();
  meta.icp_config = s.icp_text;
  meta.elevation_config = s.elevation_text;
  meta.teach_date = utc_now_iso8601();
  meta.tnr_version = TNR_VERSION;
  meta.source_captures = {o.lidar, o.base};
  meta.extra["config.teach_repeat"] = s.text;
  meta.extra["base_protocol"] = base.driver.protocol == fw::BaseProtocol::Lynx ? "lynx" : "puma";

  mapping::MapWriter writer;
  if (const mapping::MapStatus st = writer.open(o.out, meta); !st) return fail(name, kExitRuntime, with_path(o.out, st.error));

  // Scans are at most one revolution at the assembler's slowest rotor speed.
  const std::size_t capacity = drivers::scan_capacity_for(lidar.assembler);
  loc::TeachMapper teach(s.teach, s.icp.icp, s.local_map, s.elevation, base_from_sensor, capacity);
  mapping::MapNode node;
  std::string store_error;
  double scan_ms_sum = 0, scan_ms_max = 0;  // per scan after the first node (de-skew, ICP, node)
  std::uint64_t timed_scans = 0;
  // Ctrl-C / SIGTERM end a live teach: the nodes so far are committed like a finished pass.
  const PassOptions pass_options{s.odometry_buffer, o.speed, [&signals] { return signals.requested(); }};
  const auto wall0 = std::chrono::steady_clock::now();
  LoopService service("teach");
  runtime::RunStatus status;
  status.state = runtime::RunState::Teaching;
  const PassResult pass = run_pass(o.lidar, lidar, o.base, base, pass_options,
                                   [&](const fw::Scan& scan, const loc::OdometryTrack& odometry) {
    const auto t0 = std::chrono::steady_clock::now();
    const loc::TeachStep step = teach.on_scan(scan, odometry);
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    status.scans = teach.counters().scans;
    status.nodes = teach.counters().nodes;
    status.node_id = teach.counters().nodes ? teach.last_node().id : 0;
    status.distance_m = teach.counters().distance_m;
    status.inlier_ratio = step.icp.inlier_ratio;
    status.residual_m = step.icp.residual;
    status.scan_to_pose_ms = ms;
    status.scan_to_pose_max_ms = std::max(status.scan_to_pose_max_ms, ms);
    service.publish(status);
    if (step.event != loc::TeachEvent::FirstNode) {
      scan_ms_sum += ms;
      scan_ms_max = std::max(scan_ms_max, ms);
      ++timed_scans;
    }
    if (!step.new_node || !store_error.empty()) return;
    const loc::TeachNode& n = teach.last_node();
    node.id = n.id;
    node.time_s = n.time_s;
    node.pose = n.T_map_sensor;
    node.local_map = *n.local_map;
    if (const mapping::MapStatus st = writer.add_node(node); !st) store_error = st.error;
    if (n.id > 0) {
      mapping::MapEdge e;
      e.from = n.id - 1;
      e.to = n.id;
      e.T_from_to = n.T_prev_this;
      e.covariance = n.covariance;
      if (const mapping::MapStatus st = writer.add_edge(e); !st && store_error.empty()) store_error = st.error;
    }
  });
  status.state = runtime::RunState::Finished;
  service.publish(status);
  if (!pass.error.empty() && pass.lidar.source.data_packets == 0)
    return fail(name, pass.bad_input ? kExitUsage : kExitRuntime, pass.error);
  if (!store_error.empty()) return fail(name, kExitRuntime, store_error);
  const loc::TeachCounters& c = teach.counters();
  if (c.nodes == 0) return fail(name, kExitRuntime, "no node was made: no scan with odometry in the inputs");
  // A pass that did not read its whole input is not the route: its map is kept only when asked.
  const bool commit = pass.complete() || o.keep_partial;
  if (commit) {
    if (const mapping::MapStatus st = writer.commit(); !st) return fail(name, kExitRuntime, st.error);
  } else {
    writer.abort();
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();

  if (o.json) {
    nlohmann::json j = {{"out", o.out},
                        {"written", commit},
                        {"complete", pass.complete()},
                        {"incomplete", pass.incomplete},
                        {"scans", c.scans},
                        {"nodes", c.nodes},
                        {"edges", c.nodes - 1},
                        {"route_length_m", c.distance_m},
                        {"icp_accepted", c.icp_accepted},
                        {"odometry_only", c.odometry_only},
                        {"target_waits", c.target_waits},
                        {"gravity_corrections", c.gravity_corrections},
                        {"skipped", c.skipped + pass.scans_without_odometry},
                        {"odometry_samples", pass.odometry_samples},
                        {"base_faults", fault_names(pass.base_faults)},
                        {"base_malformed_lines", pass.base_malformed_lines},
                        {"scan_ms_mean", timed_scans ? scan_ms_sum / static_cast<double>(timed_scans) : 0.0},
                        {"scan_ms_max", scan_ms_max},
                        {"seconds", seconds},
                        {"stopped", pass.stopped},
                        {"lidar", to_json(pass.lidar)},
                        {"warning", pass.error}};
    print_json(j, 2);
  } else {
    std::printf("tnr teach: %llu nodes over %.1f m from %llu scans (ICP accepted %llu, odometry only %llu, skipped %llu) in %.1f s -> %s\n",
                static_cast<unsigned long long>(c.nodes), c.distance_m, static_cast<unsigned long long>(c.scans),
                static_cast<unsigned long long>(c.icp_accepted), static_cast<unsigned long long>(c.odometry_only),
                static_cast<unsigned long long>(c.skipped + pass.scans_without_odometry), seconds,
                commit ? o.out.c_str() : "not written");
    if (pass.stopped && pass.complete()) std::printf("stopped by a signal: the map holds the route up to that point\n");
    if (!pass.error.empty() && pass.complete()) std::printf("warning: %s\n", pass.error.c_str());
  }
  warn_pass_inputs(name, pass);
  if (!pass.complete() && !o.keep_partial)
    return fail(name, kExitRuntime, "the pass ended early: " + pass.incomplete + "; " + o.out +
                                        " left as it was (--keep-partial writes the part)");
  if (!pass.complete()) warn(name, "the pass ended early: " + pass.incomplete + "; " + o.out + " holds the part (--keep-partial)");
  return kExitOk;
}

}  // namespace

void add_teach_command(CLI::App& root, CommandList& commands) {
  auto o = std::make_shared<TeachOptions>();
  CLI::App* app = root.add_subcommand("teach", "Teach pass: lidar + base odometry -> a dense topometric map (.tnrmap)");
  app->add_option("--lidar", o->lidar, "Lidar source: pcap://FILE (or a .pcap path) or udp://HOST:PORT")->required();
  app->add_option("--base", o->base, "Base source: candump://FILE (or a log path), can://IFACE or sim://")->required();
  app->add_option("--out", o->out, "The dense map to write (atomically: an old file survives a failed run)")->required();
  app->add_option("--config", o->config, "Teach/repeat settings (default: the shipped teach_repeat.yaml)");
  app->add_option("--lidar-config", o->lidar_config, "HDL-32E settings (default: the shipped hdl32e.yaml)");
  app->add_option("--base-config", o->base_config, "Base settings (default: the shipped husky_a300.yaml)");
  app->add_option("--speed", o->speed, "Capture replay speed: 0 = as fast as possible, 1 = recorded pace (live sources ignore it)")
      ->check(CLI::Range(0.0, 1000.0));
  app->add_flag("--json", o->json, "Print the summary as one JSON object");
  app->add_flag("--keep-partial", o->keep_partial,
                "Write the map of a pass that ended early (a damaged or cut capture, the odometry lost, a replay "
                "stopped by a signal) instead of leaving --out as it was; exit 0, the reason on stderr");
  commands.push_back({app, [o] { return run_teach(*o); }});
}

}  // namespace tnr::tools
