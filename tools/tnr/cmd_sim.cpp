// tnr sim --world W --pass teach|repeat [--offset M] [--seed N] [--seconds S] --out DIR
// Simulates a route: DIR/lidar.pcap, DIR/base.candump, DIR/groundtruth.csv, DIR/meta.json.
// tnr sim --world W --serve ... --out DIR: the same world as the robot's hardware, in real
// time (sim_serve.cpp's part is run_serve below; docs/sim_serve.md).
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <thread>

#include <nlohmann/json.hpp>

#include "hdl32e_sim.hpp"
#include "robot_server.hpp"
#include "route_path.hpp"
#include "route_sim.hpp"
#include "serve_flags.hpp"
#include "tnr/base_settings.hpp"
#include "tnr/cli_support.hpp"
#include "tnr/simulate.hpp"
#include "tnr/stop_signals.hpp"
#include "tnr/config/config_file.hpp"
#include "tnr/drivers/candump_log.hpp"
#include "tnr/drivers/pcap_writer.hpp"
#include "world.hpp"

namespace tnr::tools {
namespace {

// config/worlds/NAME.yaml, or the .yaml given; empty with `error` naming the known worlds.
std::filesystem::path resolve_world(const std::string& world, std::string& error) {
  std::filesystem::path world_file = world;
  if (world_file.extension() != ".yaml") world_file = std::filesystem::path(default_config_dir()) / "worlds" / (world + ".yaml");
  if (std::filesystem::exists(world_file)) return world_file;
  std::string known;
  for (const auto& e : std::filesystem::directory_iterator(std::filesystem::path(default_config_dir()) / "worlds"))
    if (e.path().extension() == ".yaml") known += (known.empty() ? "" : ", ") + e.path().stem().string();
  error = "no world \"" + world + "\" (known: " + known + ")";
  return {};
}

}  // namespace

int simulate_route_files(const SimRequest& o, nlohmann::json& meta_out, std::string& error) {
  const char* name = "sim";
  const auto fail = [&](const char*, int code, const std::string& reason) {
    error = reason;
    return code;
  };
  (void)name;
  if (o.pass == "teach" && (o.offset != 0 || o.offset_ramp != 0))
    return fail(name, kExitUsage, "--offset and --offset-ramp are for repeat passes (the teach pass drives the route itself)");
  std::string world_error;
  const std::filesystem::path world_file = resolve_world(o.world, world_error);
  if (world_file.empty()) return fail(name, kExitUsage, world_error);
  const bool repeat = o.pass == "repeat";
  BaseSettings base;
  std::unique_ptr<sim::World> world;
  try {
    base = load_base_settings(config_path(o.config, "husky_a300.yaml"));
    // The static world comes from --seed alone; the people's motion differs between passes.
    world = std::make_unique<sim::World>(sim::World::load(world_file, o.seed, o.seed * 2 + (repeat ? 1 : 0), o.route));
  } catch (const config::ConfigError& e) {
    return fail(name, kExitUsage, e.what());
  }
  std::error_code ec;
  std::filesystem::create_directories(o.out, ec);
  if (ec) return fail(name, kExitRuntime, "cannot create " + o.out + ": " + ec.message());
  const std::filesystem::path dir(o.out);
  const auto wall_start = std::chrono::steady_clock::now();

  // 1. The base drives the route (closed loop through the driver and the firmware model).
  sim::RouteSimConfig rc;
  rc.seconds = o.seconds;
  rc.offset_m = o.offset;
  rc.offset_ramp_m = o.offset_ramp;
  rc.seed = o.seed * 2 + (repeat ? 1 : 0);
  // A repeat is never driven exactly as taught.
  // Unset flags take the world's motion (a campus slips), then the pass's default.
  const sim::WorldMotion& wm = world->motion();
  rc.speed_noise_sd = o.speed_noise >= 0 ? o.speed_noise : wm.speed_noise >= 0 ? wm.speed_noise : (repeat ? 0.02 : 0.0);
  rc.heading_noise_sd_rad_s =
      o.heading_noise >= 0 ? o.heading_noise : wm.heading_noise >= 0 ? wm.heading_noise : (repeat ? 0.02 : 0.0);
  rc.wheel_slip = o.slip >= 0 ? o.slip : wm.slip;
  rc.lidar_extrinsic = base.lidar_extrinsic;
  auto log = drivers::CandumpWriter::open((dir / "base.candump").string());
  if (!log.writer) return fail(name, kExitRuntime, log.error);
  bool log_ok = true;
  const sim::RouteSimResult route = sim::simulate_route(*world, rc, base.driver, [&](const fw::can::Frame& f, double t) {
    log_ok = log.writer->write(f, drivers::candump::to_log_time(t), "vcan0") && log_ok;
  });
  if (!log.writer->close() || !log_ok) return fail(name, kExitRuntime, std::string(log.writer->message()));

  // 2. The lidar rides on that trajectory.
  sim::LidarSimConfig lc;
  lc.rpm = o.rpm;
  lc.dual_return = o.dual;
  lc.seed = o.seed * 2 + (repeat ? 1 : 0);
  auto pcap = drivers::PcapWriter::open((dir / "lidar.pcap").string());
  if (!pcap.writer) return fail(name, kExitRuntime, pcap.error);
  bool pcap_ok = true;
  sim::Hdl32eSim lidar(lc, *world);
  lidar.run(*route.trajectory, [&](const drivers::LidarPacket& p) {
    pcap_ok = pcap.writer->write(p) == drivers::WriteStatus::Ok && pcap_ok;
  });
  if (pcap.writer->close() != drivers::WriteStatus::Ok || !pcap_ok)
    return fail(name, kExitRuntime, std::string(pcap.writer->message()));

  // 3. Ground truth and the description of the run.
  {
    std::ofstream gt(dir / "groundtruth.csv");
    gt << "t,x,y,z,roll,pitch,yaw\n";
    char line[192];
    for (const sim::TruthSample& s : route.truth) {
      std::snprintf(line, sizeof line, "%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f\n", s.t, s.x, s.y, s.z, s.roll, s.pitch, s.yaw);
      gt << line;
    }
    if (!gt) return fail(name, kExitRuntime, "cannot write " + (dir / "groundtruth.csv").string());
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  const double sim_seconds = route.trajectory->end_s() - route.trajectory->start_s();
  nlohmann::json meta = {{"world", world->name()},
                         {"route", world->route_name()},
                         {"world_file", world_file.string()},
                         {"seed", o.seed},
                         {"pass", o.pass},
                         {"offset", o.offset},
                         {"offset_ramp", o.offset_ramp},
                         {"lidar_extrinsic", rc.lidar_extrinsic},
                         {"start_time", route.trajectory->start_s()},
                         {"seconds", sim_seconds},
                         {"route_length_m", route.route_length_m},
                         {"distance_m", route.distance_m},
                         {"reached_end", route.reached_end},
                         {"protocol", base.driver.protocol == fw::BaseProtocol::Lynx ? "lynx" : "puma"},
                         {"rpm", o.rpm},
                         {"dual_return", o.dual},
                         {"wheel_slip", rc.wheel_slip},
                         {"speed_noise", rc.speed_noise_sd},
                         {"heading_noise", rc.heading_noise_sd_rad_s},
                         {"data_packets", lidar.data_packets()},
                         {"position_packets", lidar.position_packets()},
                         {"can_frames", route.frames},
                         {"ground_truth_rows", route.truth.size()}};
  {
    std::ofstream m(dir / "meta.json");
    m << meta.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) << '\n';
    if (!m) return fail(name, kExitRuntime, "cannot write " + (dir / "meta.json").string());
  }
  meta["wall_seconds"] = wall;
  meta["real_time_factor"] = wall > 0 ? sim_seconds / wall : 0.0;
  meta_out = meta;
  return kExitOk;
}

namespace {

// --- tnr sim --serve -----------------------------------------------------------------------

// --obstacle-at and --obstacle-clear-after; kExitOk, or kExitUsage with `error`.
int serve_obstacle(const SimRequest& o, const sim::World& world, sim::RobotServerConfig& c, std::string& error) {
  if (!o.obstacle_at.empty()) {
    c.obstacle_along_m = sim::parse_non_negative(o.obstacle_at, "--obstacle-at", error);
    if (!c.obstacle_along_m) return kExitUsage;
    const double length = sim::Path(world.route(), 0.0).length();
    if (*c.obstacle_along_m > length) {
      char text[160];
      std::snprintf(text, sizeof text, "--obstacle-at %s: the route of %s is %.1f m long", o.obstacle_at.c_str(),
                    world.name().c_str(), length);
      error = text;
      return kExitUsage;
    }
  }
  if (!o.obstacle_clear_after.empty()) {
    if (!c.obstacle_along_m) {
      error = "--obstacle-clear-after needs --obstacle-at";
      return kExitUsage;
    }
    c.obstacle_clear_after_s = sim::parse_non_negative(o.obstacle_clear_after, "--obstacle-clear-after", error);
    if (!c.obstacle_clear_after_s) return kExitUsage;
  }
  return kExitOk;
}

// The serve's flags checked into the server's config; kExitOk, or kExitUsage with `error`.
int serve_config(const SimRequest& o, const sim::World& world, const BaseSettings& base, sim::RobotServerConfig& c,
                 std::string& error) {
  if (o.pass_given || o.offset_given || o.noise_given) {
    error = "--pass, --offset, --speed-noise and --heading-noise describe a simulated pass, not --serve "
            "(the served robot goes where its bus commands take it; --start-offset moves its start)";
    return kExitUsage;
  }
  c.seed = o.seed;
  c.seconds = o.seconds;
  c.out_dir = o.out;
  c.base = base.driver;
  c.lidar_extrinsic = base.lidar_extrinsic;
  c.wheel_slip = o.slip >= 0 ? o.slip : world.motion().slip;
  c.lidar.rpm = o.rpm;
  c.lidar.dual_return = o.dual;
  c.lidar_port = static_cast<std::uint16_t>(o.lidar_port);
  // The sensor's own pair (2368, 8308) by default; another data port takes the port after it.
  c.position_port = static_cast<std::uint16_t>(o.lidar_port == 2368 ? 8308 : o.lidar_port + 1);
  c.base_port = static_cast<std::uint16_t>(o.base_port);
  if (!o.lidar_address.empty()) c.lidar_ip = o.lidar_address;
  if (!o.lidar_dest.empty()) c.lidar_to_ip = o.lidar_dest;
  if (!o.base_address.empty()) c.base_ip = o.base_address;
  if (!o.start_offset.empty()) {
    const auto v = sim::parse_finite(o.start_offset, "--start-offset", error);
    if (!v) return kExitUsage;
    c.start_offset_m = *v;
  }
  if (const int code = serve_obstacle(o, world, c, error); code != kExitOk) return code;
  if (!o.lidar_dropout.empty() && !(c.lidar_dropout = sim::parse_window(o.lidar_dropout, "--lidar-dropout", error)))
    return kExitUsage;
  if (!o.base_fault.empty() &&
      !(c.base_fault = sim::parse_base_fault(o.base_fault, base.driver.nodes, "--base-fault", error)))
    return kExitUsage;
  return kExitOk;
}

// Flags only a serve takes, given without --serve.
std::string serve_only_flag(const SimRequest& o) {
  if (!o.start_offset.empty()) return "--start-offset";
  if (!o.obstacle_at.empty()) return "--obstacle-at";
  if (!o.obstacle_clear_after.empty()) return "--obstacle-clear-after";
  if (!o.lidar_dropout.empty()) return "--lidar-dropout";
  if (!o.base_fault.empty()) return "--base-fault";
  if (o.progress) return "--progress";
  if (!o.lidar_address.empty()) return "--lidar-address";
  if (!o.lidar_dest.empty()) return "--lidar-dest";
  if (!o.base_address.empty()) return "--base-address";
  return {};
}

void print_progress(const sim::RobotServer& server) {
  const sim::TruthSample t = server.truth();
  const sim::RobotServerTotals n = server.totals();
  std::fprintf(stderr, "serve %5.1f s: x %.2f y %.2f yaw %.1f deg, %.2f m driven, %llu lidar packets, %llu frames in\n",
               n.seconds, t.x, t.y, t.yaw * 180.0 / M_PI, n.distance_m,
               static_cast<unsigned long long>(n.data_packets), static_cast<unsigned long long>(n.frames_in));
}

// Runs the server on its own thread while this one waits for Ctrl-C / SIGTERM (blocked
// before the threads start, so they inherit the mask and only this thread takes them).
bool serve_until_stopped(sim::RobotServer& server, bool progress) {
  StopSignals signals;
  std::atomic<bool> done{false};
  bool ok = true;
  std::thread worker([&] {
    ok = server.run();
    done = true;
  });
  double next_progress_s = 1.0;
  while (!done) {
    if (signals.requested()) server.stop();
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    if (progress && server.serving() && server.totals().seconds >= next_progress_s) {
      print_progress(server);
      next_progress_s += 1.0;
    }
  }
  worker.join();
  return ok;
}

int run_serve(const SimRequest& o) {
  std::string error;
  const std::filesystem::path world_file = resolve_world(o.world, error);
  if (world_file.empty()) return fail("sim", kExitUsage, error);
  BaseSettings base;
  std::unique_ptr<sim::World> world;
  try {
    base = load_base_settings(config_path(o.config, "husky_a300.yaml"));
    // The static world of a pass with this seed; the people walk as in its repeat.
    world = std::make_unique<sim::World>(sim::World::load(world_file, o.seed, o.seed * 2 + 1, o.route));
  } catch (const config::ConfigError& e) {
    return fail("sim", kExitUsage, e.what());
  }
  sim::RobotServerConfig config;
  config.world_file = world_file.string();
  if (const int code = serve_config(o, *world, base, config, error); code != kExitOk) return fail("sim", code, error);
  auto server = sim::RobotServer::open(*world, config, error);
  if (!server) return fail("sim", kExitRuntime, error);
  std::fprintf(stderr, "tnr sim: serving %s: lidar %s, base %s (Ctrl-C stops)\n", world->name().c_str(),
               server->lidar_uri().c_str(), server->base_uri().c_str());
  if (!serve_until_stopped(*server, o.progress)) return fail("sim", kExitRuntime, server->error());
  const sim::RobotServerTotals t = server->totals();
  if (o.json) {
    std::ifstream in(std::filesystem::path(o.out) / "meta.json");
    print_json(nlohmann::json::parse(in, nullptr, false));
  } else {
    std::printf("served %.1f s of %s (seed %llu): %.2f m driven, %llu lidar packets sent (%llu withheld), "
                "%llu CAN frames in, %llu out -> %s\n",
                t.seconds, world->name().c_str(), static_cast<unsigned long long>(o.seed), t.distance_m,
                static_cast<unsigned long long>(t.data_packets), static_cast<unsigned long long>(t.packets_withheld),
                static_cast<unsigned long long>(t.frames_in), static_cast<unsigned long long>(t.frames_out),
                o.out.c_str());
  }
  return kExitOk;
}

// CLI11's Range lets NaN through (every comparison with it is false): refused here.
std::string non_finite_flag(const SimRequest& o) {
  const std::pair<const char*, double> values[] = {{"--seconds", o.seconds}, {"--offset", o.offset}, {"--offset-ramp", o.offset_ramp},
                                                   {"--rpm", o.rpm},         {"--slip", o.slip},
                                                   {"--speed-noise", o.speed_noise}, {"--heading-noise", o.heading_noise}};
  for (const auto& [flag, value] : values)
    if (!std::isfinite(value)) return flag;
  return {};
}

int run_sim(const SimRequest& o) {
  if (const std::string flag = non_finite_flag(o); !flag.empty())
    return fail("sim", kExitUsage, flag + " must be a finite number");
  if (o.serve) return run_serve(o);
  if (const std::string flag = serve_only_flag(o); !flag.empty())
    return fail("sim", kExitUsage, flag + " is for --serve");
  nlohmann::json meta;
  std::string error;
  if (const int code = simulate_route_files(o, meta, error); code != kExitOk) return fail("sim", code, error);
  const double sim_seconds = meta["seconds"].get<double>();
  if (o.json) {
    print_json(meta);
  } else {
    std::printf("simulated %.1f s of %s (%s pass, offset %.2f m, seed %llu): %.1f m driven, %llu lidar packets, "
                "%llu CAN frames -> %s (%.1fx real time)\n",
                sim_seconds, meta["world"].get<std::string>().c_str(), o.pass.c_str(), o.offset,
                static_cast<unsigned long long>(o.seed), meta["distance_m"].get<double>(),
                meta["data_packets"].get<unsigned long long>(), meta["can_frames"].get<unsigned long long>(),
                o.out.c_str(), meta["real_time_factor"].get<double>());
  }
  return kExitOk;
}

void add_serve_options(CLI::App& app, SimRequest& o) {
  app.add_flag("--serve", o.serve,
               "Play the robot's hardware in real time: the lidar's UDP stream and the base's motor bus "
               "(slcan over UDP), the robot moving only as its bus commands it (docs/sim_serve.md)");
  app.add_option("--start-offset", o.start_offset, "Serve: start this far to the left of the taught start, m");
  app.add_option("--obstacle-at", o.obstacle_at, "Serve: a 0.6 x 0.6 x 1.0 m box on the route, M m along it");
  app.add_option("--obstacle-clear-after", o.obstacle_clear_after, "Serve: the box goes S s after the start");
  app.add_option("--lidar-dropout", o.lidar_dropout, "Serve: T:S, no lidar packets from T s after the start for S s");
  app.add_option("--base-fault", o.base_fault,
                 "Serve: T:NODE, one controller silent from T s on (NODE: wheel 0-3 RL FL FR RR, or its id, "
                 "Lynx 101-104)");
  app.add_option("--lidar-port", o.lidar_port, "Serve: data packets to the --lidar-dest's port P (position packets "
                 "to 8308 with 2368, else P+1)")
      ->check(CLI::Range(1, 65534))
      ->capture_default_str();
  app.add_option("--base-port", o.base_port, "Serve: the base bus on the --base-address's port P (0: a free port)")
      ->check(CLI::Range(0, 65535))
      ->capture_default_str();
  app.add_option("--lidar-address", o.lidar_address,
                 "Serve: the sensor's IPv4 address, its packets' source (default 127.0.0.1; the HDL-32E's is 192.168.1.201)");
  app.add_option("--lidar-dest", o.lidar_dest, "Serve: the robot PC's IPv4 address, the packets' destination (default 127.0.0.1)");
  app.add_option("--base-address", o.base_address,
                 "Serve: the MCU's IPv4 address, the base bus's (default 127.0.0.1; the A300's is 192.168.131.2)");
  app.add_flag("--progress", o.progress, "Serve: one progress line a second on stderr");
}

}  // namespace

void add_sim_command(CLI::App& root, CommandList& commands) {
  auto o = std::make_shared<SimRequest>();
  CLI::App* app = root.add_subcommand("sim", "Simulate a route: HDL-32E capture, base log, ground truth");
  app->add_option("--world", o->world, "hallway, terrace, forest, underpass, loop, campus (config/worlds/), or a world .yaml")
      ->required();
  app->add_option("--pass", o->pass, "teach, or repeat (noisy, may be offset)")
      ->check(CLI::IsMember({"teach", "repeat"}))
      ->capture_default_str();
  app->add_option("--offset", o->offset, "Repeat: lateral offset from the taught path, m (positive left)")
      ->check(CLI::Range(-3.0, 3.0));
  app->add_option("--offset-ramp", o->offset_ramp,
                  "Repeat: reach --offset this far along the route, from 0 at the start (m; 0: offset from the start)")
      ->check(CLI::Range(0.0, 1000.0));
  app->add_option("--seed", o->seed, "Fixes the world (and the noise)")->capture_default_str();
  app->add_option("--seconds", o->seconds, "Stop after S s (default: at the route's end; --serve: at Ctrl-C)")->check(CLI::Range(0.0, 3600.0));
  app->add_option("--out", o->out, "Folder for lidar.pcap, base.candump, groundtruth.csv, meta.json")->required();
  app->add_option("--config", o->config, "Base settings YAML (default: config/husky_a300.yaml)");
  app->add_option("--rpm", o->rpm, "Lidar rotation speed")->check(CLI::Range(300.0, 1200.0))->capture_default_str();
  app->add_flag("--dual", o->dual, "Dual-return mode");
  app->add_option("--slip", o->slip, "Wheel slip: the fraction of wheel travel that does not move the base (default: the world's)")
      ->check(CLI::Range(0.0, 0.5));
  app->add_option("--route", o->route, "A world's named route (campus: inner 188 m, outer 284 m; default: its first)");
  app->add_option("--speed-noise", o->speed_noise, "Relative speed noise (sd) per control period")->check(CLI::Range(0.0, 0.5));
  app->add_option("--heading-noise", o->heading_noise, "Turn-rate noise (sd, rad/s)")->check(CLI::Range(0.0, 0.5));
  app->add_flag("--json", o->json, "Print the run's description as one JSON object");
  add_serve_options(*app, *o);
  commands.push_back({app, [o, app] {
    o->pass_given = app->count("--pass") > 0;
    o->offset_given = app->count("--offset") + app->count("--offset-ramp") > 0;
    o->noise_given = app->count("--speed-noise") + app->count("--heading-noise") > 0;
    return run_sim(*o);
  }});
}

}  // namespace tnr::tools
