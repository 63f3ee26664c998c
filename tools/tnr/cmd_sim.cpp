// tnr sim --world W --pass teach|repeat [--offset M] [--seed N] [--seconds S] --out DIR
// Simulates a route: DIR/lidar.pcap, DIR/base.candump, DIR/groundtruth.csv, DIR/meta.json.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>

#include <nlohmann/json.hpp>

#include "hdl32e_sim.hpp"
#include "route_sim.hpp"
#include "tnr/base_settings.hpp"
#include "tnr/cli_support.hpp"
#include "tnr/simulate.hpp"
#include "tnr/config/config_file.hpp"
#include "tnr/drivers/candump_log.hpp"
#include "tnr/drivers/pcap_writer.hpp"
#include "world.hpp"

namespace tnr::tools {
namespace {



}  // namespace

int simulate_route_files(const SimRequest& o, nlohmann::json& meta_out, std::string& error) {
  const char* name = "sim";
  const auto fail = [&](const char*, int code, const std::string& reason) {
    error = reason;
    return code;
  };
  (void)name;
  if (o.pass == "teach" && o.offset != 0)
    return fail(name, kExitUsage, "--offset is for repeat passes (the teach pass drives the route itself)");
  std::filesystem::path world_file = o.world;
  if (world_file.extension() != ".yaml") world_file = std::filesystem::path(default_config_dir()) / "worlds" / (o.world + ".yaml");
  if (!std::filesystem::exists(world_file)) {
    std::string known;
    for (const auto& e : std::filesystem::directory_iterator(std::filesystem::path(default_config_dir()) / "worlds"))
      if (e.path().extension() == ".yaml") known += (known.empty() ? "" : ", ") + e.path().stem().string();
    return fail(name, kExitUsage, "no world \"" + o.world + "\" (known: " + known + ")");
  }
  const bool repeat = o.pass == "repeat";
  BaseSettings base;
  std::unique_ptr<sim::World> world;
  try {
    base = load_base_settings(config_path(o.config, "husky_a300.yaml"));
    // The static world comes from --seed alone; the people's motion differs between passes.
    world = std::make_unique<sim::World>(sim::World::load(world_file, o.seed, o.seed * 2 + (repeat ? 1 : 0)));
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
  rc.seed = o.seed * 2 + (repeat ? 1 : 0);
  // A repeat is never driven exactly as taught.
  rc.speed_noise_sd = o.speed_noise >= 0 ? o.speed_noise : (repeat ? 0.02 : 0.0);
  rc.heading_noise_sd_rad_s = o.heading_noise >= 0 ? o.heading_noise : (repeat ? 0.02 : 0.0);
  rc.wheel_slip = o.slip;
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
                         {"world_file", world_file.string()},
                         {"seed", o.seed},
                         {"pass", o.pass},
                         {"offset", o.offset},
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
    m << meta.dump(2) << '\n';
    if (!m) return fail(name, kExitRuntime, "cannot write " + (dir / "meta.json").string());
  }
  meta["wall_seconds"] = wall;
  meta["real_time_factor"] = wall > 0 ? sim_seconds / wall : 0.0;
  meta_out = meta;
  return kExitOk;
}

namespace {

int run_sim(const SimRequest& o) {
  nlohmann::json meta;
  std::string error;
  if (const int code = simulate_route_files(o, meta, error); code != kExitOk) return fail("sim", code, error);
  const double sim_seconds = meta["seconds"].get<double>();
  if (o.json) {
    std::cout << meta.dump() << '\n';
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

}  // namespace

void add_sim_command(CLI::App& root, CommandList& commands) {
  auto o = std::make_shared<SimRequest>();
  CLI::App* app = root.add_subcommand("sim", "Simulate a route: HDL-32E capture, base log, ground truth");
  app->add_option("--world", o->world, "hallway, terrace, forest, underpass, loop (config/worlds/), or a world .yaml")
      ->required();
  app->add_option("--pass", o->pass, "teach, or repeat (noisy, may be offset)")
      ->check(CLI::IsMember({"teach", "repeat"}))
      ->capture_default_str();
  app->add_option("--offset", o->offset, "Repeat: lateral offset from the taught path, m (positive left)")
      ->check(CLI::Range(-3.0, 3.0));
  app->add_option("--seed", o->seed, "Fixes the world (and the noise)")->capture_default_str();
  app->add_option("--seconds", o->seconds, "Stop after S s (default: at the route's end)")->check(CLI::Range(0.0, 3600.0));
  app->add_option("--out", o->out, "Folder for lidar.pcap, base.candump, groundtruth.csv, meta.json")->required();
  app->add_option("--config", o->config, "Base settings YAML (default: config/husky_a300.yaml)");
  app->add_option("--rpm", o->rpm, "Lidar rotation speed")->check(CLI::Range(300.0, 1200.0))->capture_default_str();
  app->add_flag("--dual", o->dual, "Dual-return mode");
  app->add_option("--slip", o->slip, "Wheel slip: the fraction of wheel travel that does not move the base")
      ->check(CLI::Range(0.0, 0.5));
  app->add_option("--speed-noise", o->speed_noise, "Relative speed noise (sd) per control period")->check(CLI::Range(0.0, 0.5));
  app->add_option("--heading-noise", o->heading_noise, "Turn-rate noise (sd, rad/s)")->check(CLI::Range(0.0, 0.5));
  app->add_flag("--json", o->json, "Print the run's description as one JSON object");
  commands.push_back({app, [o] { return run_sim(*o); }});
}

}  // namespace tnr::tools
