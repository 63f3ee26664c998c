// tnr base status --base URI           read-only: listen to the controllers, print their state
// tnr base drive --base URI --v V --w W --seconds S --yes-the-robot-is-clear   bench tests
// tnr base record ...                  (cmd_base_record.cpp)
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <thread>

#include <nlohmann/json.hpp>

#include "tnr/base_bus.hpp"
#include "tnr/cli_support.hpp"
#include "tnr/config/config_file.hpp"
#include "tnr/stop_signals.hpp"

namespace tnr::tools {
namespace {

using Clock = std::chrono::steady_clock;

struct BaseOptions {
  std::string bus;
  std::string config;
  std::string protocol;
  double seconds = 1.0;
  double v = 0, w = 0;
  bool clear = false;
  bool json = false;
};

bool load(const BaseOptions& o, const char* name, BaseSettings& settings, int& code) {
  try {
    settings = load_base_settings(config_path(o.config, base_config_for(o.protocol).c_str()));
  } catch (const config::ConfigError& e) {
    code = fail(name, kExitUsage, e.what());
    return false;
  }
  return true;
}

nlohmann::json status_json(const drivers::BaseDriver& d) {
  const auto& s = d.status();
  std::array<char, 128> buf{};
  nlohmann::json nodes = nlohmann::json::array();
  for (std::size_t i = 0; i < 4; ++i) {
    const auto& n = s.nodes[i];
    nodes.push_back({{"id", d.config().nodes[i]},
                     {"seen", n.seen},
                     {"speed_rad_s", n.speed_rad_s},
                     {"travel_rad", n.travel_rad},
                     {"current_a", n.current_a},
                     {"voltage_v", n.voltage_v},
                     {"motor_temp_c", n.motor_temp_c},
                     {"mcu_temp_c", n.mcu_temp_c},
                     {"pcb_temp_c", n.pcb_temp_c},
                     {"status_flags", n.status_flags},
                     {"warning_flags", n.warning_flags},
                     {"error_flags", n.error_flags},
                     {"frames", n.frames}});
  }
  return {{"state", drivers::to_string(s.state)},
          {"faults", drivers::describe_faults(s.faults, buf)},
          {"estop", s.estop},
          {"bus_off", s.bus_off},
          {"error_passive", s.error_passive},
          {"battery_v", s.battery_v},
          {"frames", s.frames},
          {"ignored", s.ignored},
          {"wrong_length", s.wrong_length},
          {"nodes", nodes}};
}

int run_base_status(const BaseOptions& o) {
  const char* name = "base status";
  BaseSettings settings;
  int code = 0;
  if (!load(o, name, settings, code)) return code;
  drivers::CanOpenResult opened = open_base_bus(o.bus.empty() ? settings.bus : o.bus, settings, 1.0);
  if (!opened.bus) return fail(name, opened.bad_input ? kExitUsage : kExitRuntime, opened.error);
  drivers::BaseDriver driver(settings.driver);  // fed frames only: nothing is ever written
  const auto end = Clock::now() + std::chrono::duration<double>(o.seconds);
  drivers::TimedFrame f;
  while (Clock::now() < end) {
    const auto st = opened.bus->read(f, std::chrono::milliseconds(20));
    if (st == drivers::CanReadStatus::Frame) driver.on_frame(f.frame, f.stamp_s);
    if (st == drivers::CanReadStatus::EndOfStream) break;
    if (st == drivers::CanReadStatus::Error) return fail(name, kExitRuntime, std::string(opened.bus->message()));
  }
  const nlohmann::json j = status_json(driver);
  if (o.json) {
    print_json(j);
  } else {
    std::printf("base: %s, faults %s, e-stop %s, bus %s, battery %.1f V\n", j["state"].get<std::string>().c_str(),
                j["faults"].get<std::string>().c_str(), driver.status().estop ? "ENGAGED" : "released",
                driver.status().bus_off ? "OFF" : "ok", driver.status().battery_v);
    for (const auto& n : j["nodes"])
      std::printf("  node %3d: %s  %7.2f rad/s  motor %.1f C  errors 0x%08x\n", n["id"].get<int>(),
                  n["seen"].get<bool>() ? "reporting" : "SILENT   ", n["speed_rad_s"].get<double>(),
                  n["motor_temp_c"].get<double>(), n["error_flags"].get<unsigned>());
  }
  for (const auto& s : driver.status().nodes)
    if (!s.seen) return fail(name, kExitRuntime, "some controllers sent nothing (see above)");
  return kExitOk;
}

// Pumps the bus until `until`: every frame to the driver, a tick (and its frames to the bus)
// every control period. `command` gives the upstream command at a tick.
template <class Command>
void pump(drivers::CanBus& bus, drivers::BaseDriver& driver, Clock::time_point until, double period_s,
          Clock::time_point& next_tick, StopSignals& stop, bool& interrupted, Command command) {
  std::array<fw::can::Frame, drivers::BaseDriver::kMaxFramesPerTick> out{};
  drivers::TimedFrame f;
  while (Clock::now() < until && !interrupted) {
    const auto wait = std::chrono::duration_cast<std::chrono::milliseconds>(next_tick - Clock::now());
    const auto st = bus.read(f, std::max(wait, std::chrono::milliseconds(0)));
    if (st == drivers::CanReadStatus::Frame) driver.on_frame(f.frame, f.stamp_s);
    if (Clock::now() >= next_tick) {
      const double now = std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
      command(now);
      const std::size_t n = driver.tick(now, out);
      for (std::size_t i = 0; i < n; ++i) bus.write(out[i]);
      next_tick += std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(period_s));
      if (stop.requested()) interrupted = true;
    }
  }
}

int run_drive(const BaseOptions& o) {
  const char* name = "base drive";
  if (!o.clear)
    return fail(name, kExitUsage, "refusing to move the base without --yes-the-robot-is-clear (lift it or clear the area)");
  if (!std::isfinite(o.v) || !std::isfinite(o.w)) return fail(name, kExitUsage, "--v and --w must be numbers");
  BaseSettings settings;
  int code = 0;
  if (!load(o, name, settings, code)) return code;
  const auto& lim = settings.driver.limits;
  if (std::abs(o.v) > lim.max_v_m_s || std::abs(o.w) > lim.max_w_rad_s)
    return fail(name, kExitUsage, "--v/--w beyond the limits of " + settings.file.string() + " (max_v " +
                                      std::to_string(lim.max_v_m_s) + ", max_w " + std::to_string(lim.max_w_rad_s) + ")");
  const std::string uri = o.bus.empty() ? settings.bus : o.bus;
  if (uri.rfind("candump://", 0) == 0) return fail(name, kExitUsage, "a log cannot be driven: use can://IFACE or sim://");
  drivers::CanOpenResult opened = open_base_bus(uri, settings, 1.0);
  if (!opened.bus) return fail(name, opened.bad_input ? kExitUsage : kExitRuntime, opened.error);
  drivers::CanBus& bus = *opened.bus;
  drivers::BaseDriver driver(settings.driver);
  StopSignals stop;
  bool interrupted = false;
  const double period = 1.0 / settings.driver.demand_hz;
  auto next_tick = Clock::now();

  // 1. Listen (zero demands) until every controller reports, at most 1 s.
  const auto listen_end = Clock::now() + std::chrono::seconds(1);
  while (Clock::now() < listen_end && !interrupted) {
    pump(bus, driver, std::min(listen_end, Clock::now() + std::chrono::milliseconds(100)), period, next_tick, stop,
         interrupted, [](double) {});
    const double now = std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
    if (driver.resume(now) == drivers::ResumeStatus::Running) break;
  }
  std::array<char, 128> buf{};
  if (driver.status().state != drivers::BaseState::Running)
    return fail(name, kExitRuntime,
                std::string("the base cannot run: ") + drivers::describe_faults(driver.status().faults, buf));

  // 2. Drive: the command is repeated every period, as an upstream planner does.
  const auto start_pose = driver.odometry().pose();
  const auto t0 = Clock::now();
  const auto drive_end = t0 + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(o.seconds));
  pump(bus, driver, drive_end, period, next_tick, stop, interrupted,
       [&](double now) {
         if (driver.status().state == drivers::BaseState::Running) driver.command(o.v, o.w, now);
       });
  const double driven = std::chrono::duration<double>(Clock::now() - t0).count();
  const bool faulted = driver.status().state == drivers::BaseState::Fault;
  // 3. Stop: zero demands for a few periods so every controller has them.
  driver.stop();
  bool ignore = false;
  pump(bus, driver, Clock::now() + std::chrono::milliseconds(200), period, next_tick, stop, ignore, [](double) {});

  const auto& p = driver.odometry().pose();
  if (o.json) {
    nlohmann::json j = status_json(driver);
    j["final"] = {{"x", p.x - start_pose.x}, {"y", p.y - start_pose.y}, {"yaw", p.yaw - start_pose.yaw}};
    j["updates"] = driver.odometry().updates();
    j["seconds"] = driven;
    j["interrupted"] = interrupted;
    j["frames_out"] = bus.counters().frames_out;
    j["write_failures"] = bus.counters().write_failures;
    print_json(j);
  } else {
    std::printf("drove %.2f s at v %.2f m/s, w %.2f rad/s%s: x %.3f m, y %.3f m, yaw %.3f rad\n", driven, o.v, o.w,
                interrupted ? " (interrupted)" : "", p.x - start_pose.x, p.y - start_pose.y, p.yaw - start_pose.yaw);
  }
  if (faulted)
    return fail(name, kExitRuntime, std::string("stopped by a fault: ") + drivers::describe_faults(driver.status().faults, buf));
  return kExitOk;
}

}  // namespace

void add_base_command(CLI::App& root, CommandList& commands) {
  CLI::App* base = root.add_subcommand("base", "The Husky base over CAN: status, drive, record");
  base->require_subcommand(1);
  const auto common = [](CLI::App* app, BaseOptions& o) {
    app->add_option("--base", o.bus, "can://IFACE, sim:// (in-process model) (default: the config's bus)");
    app->add_option("--config", o.config, "Base settings YAML (default: config/husky_a300.yaml)");
    app->add_option("--protocol", o.protocol, "lynx (A300) or puma (A200), picks the shipped config")
        ->check(CLI::IsMember({"lynx", "puma"}));
    app->add_flag("--json", o.json, "Print one JSON object");
  };
  {
    auto o = std::make_shared<BaseOptions>();
    CLI::App* app = base->add_subcommand("status", "Listen to the controllers (read-only) and print their state");
    common(app, *o);
    app->add_option("--seconds", o->seconds, "How long to listen")->check(CLI::Range(0.05, 3600.0))->capture_default_str();
    commands.push_back({app, [o] { return run_base_status(*o); }});
  }
  {
    auto o = std::make_shared<BaseOptions>();
    CLI::App* app = base->add_subcommand("drive", "Drive at a fixed (v, w) for a bench test, then stop");
    common(app, *o);
    app->add_option("--v", o->v, "Linear speed, m/s")->required();
    app->add_option("--w", o->w, "Angular speed, rad/s")->required();
    app->add_option("--seconds", o->seconds, "How long")->required()->check(CLI::Range(0.0, 600.0));
    app->add_flag("--yes-the-robot-is-clear", o->clear, "Confirm the wheels are off the ground or the area is clear");
    commands.push_back({app, [o] { return run_drive(*o); }});
  }
  add_base_record_command(*base, commands);
}

}  // namespace tnr::tools
