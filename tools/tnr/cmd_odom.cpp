// tnr odom SOURCE [--protocol lynx|puma] [--wheel-radius R] [--track W] [--json]
// Replays a base log through the same driver code the robot runs and prints the odometry.
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>

#include <nlohmann/json.hpp>

#include "tnr/base_bus.hpp"
#include "tnr/drivers/candump_log.hpp"
#include "tnr/cli_support.hpp"
#include "tnr/map_sources.hpp"
#include "tnr/odom_replay.hpp"
#include "tnr/config/config_file.hpp"

namespace tnr::tools {
namespace {

struct OdomOptions {
  std::string source;
  std::string protocol;
  std::string config;
  std::optional<double> wheel_radius, track, track_multiplier;
  bool json = false;
};

// Why a replayed log gave no odometry at all, naming the cause, or empty when it gave some.
std::string why_no_odometry(const OdomReplay& replay, const BaseSettings& settings) {
  const drivers::BaseDriver& driver = replay.driver;
  if (driver.odometry().updates() > 0) return {};
  const auto& st = driver.status();
  const bool travel = settings.driver.odometry_source == drivers::BaseDriverConfig::OdometrySource::Travel;
  std::uint64_t inputs = 0, other = 0;
  for (const auto& n : st.nodes) {
    inputs += travel ? n.travel_frames : n.speed_frames;
    other += travel ? n.speed_frames : n.travel_frames;
  }
  if (inputs == 0 && st.wrong_length > 0)
    return std::string("no wheel ") + (travel ? "travel" : "speed") + " frame could be read (" + std::to_string(st.wrong_length) +
           " frames of the wrong length)";
  static constexpr const char* kWheel[4] = {"rear left", "front left", "front right", "rear right"};
  std::string silent;
  for (std::size_t i = 0; i < 4; ++i)
    if (!st.nodes[i].seen)
      silent += (silent.empty() ? "" : ", ") + std::string(kWheel[i]) + " (id " + std::to_string(settings.driver.nodes[i]) + ")";
  if (!silent.empty())
    return "no feedback from the " + silent + " controller" + (silent.find(',') != std::string::npos ? "s" : "") +
           " in the whole log; the odometry needs all four wheels (are the config's `nodes` this robot's?)";
  if (inputs == 0 && other > 0)
    return travel ? "the log holds wheel speeds but no wheel travel: set `odometry: {source: velocity}` in " +
                        settings.file.string() + " to integrate the speeds"
                  : "the log holds wheel travel but no wheel speeds: set `odometry: {source: travel}` in " +
                        settings.file.string();
  if (inputs == 0) return "the log holds no wheel feedback frames (" + std::to_string(st.frames) + " frames, none feedback)";
  return "the wheels never reported together (" + std::to_string(inputs) + " feedback frames)";
}

int run_odom(const OdomOptions& o) {
  const char* name = "odom";
  BaseSettings settings;
  try {
    settings = load_base_settings(config_path(o.config, base_config_for(o.protocol).c_str()));
  } catch (const config::ConfigError& e) {
    return fail(name, kExitUsage, e.what());
  }
  if (!o.protocol.empty() && (o.protocol == "puma") != (settings.driver.protocol == fw::BaseProtocol::Puma))
    return fail(name, kExitUsage, "--protocol " + o.protocol + " contradicts " + settings.file.string());
  if (o.wheel_radius) settings.driver.geometry.wheel_radius_m = *o.wheel_radius;
  if (o.track) settings.driver.geometry.track_m = *o.track;
  if (o.track_multiplier) settings.driver.geometry.track_multiplier = *o.track_multiplier;
  if (o.source.rfind("can://", 0) == 0 || o.source.rfind("sim://", 0) == 0)
    return fail(name, kExitUsage, "odom reads a base log (candump://FILE); record one with tnr base record");

  drivers::CanOpenResult opened = open_base_bus(o.source, settings, 0.0);
  if (!opened.bus) return fail(name, opened.bad_input ? kExitUsage : kExitRuntime, opened.error);
  drivers::CanBus& bus = *opened.bus;

  OdomReplay replay(settings);
  if (!replay.run(bus)) return fail(name, replay.bad_log ? kExitUsage : kExitRuntime, o.source + ": " + replay.error);
  if (!replay.started) return fail(name, kExitUsage, "the log holds no frame: " + o.source);
  if (const std::string why = why_no_odometry(replay, settings); !why.empty())
    return fail(name, kExitUsage, o.source + ": no odometry: " + why);
  const drivers::BaseDriver& driver = replay.driver;
  const std::uint32_t faults_seen = replay.faults_seen;
  const double first = replay.first, last = replay.last;
  const auto& odom = driver.odometry();
  const auto& st = driver.status();
  std::array<char, 128> buf{};
  if (o.json) {
    nlohmann::json j;
    j["final"] = {{"x", odom.pose().x}, {"y", odom.pose().y}, {"yaw", odom.pose().yaw}};
    j["updates"] = odom.updates();
    j["faults"] = fault_names(faults_seen);
    j["distance_m"] = odom.distance_m();
    const auto& P = odom.covariance();
    j["covariance"] = {{P(0, 0), P(0, 1), P(0, 2)}, {P(1, 0), P(1, 1), P(1, 2)}, {P(2, 0), P(2, 1), P(2, 2)}};
    j["frames"] = st.frames;
    j["ignored"] = st.ignored;
    j["wrong_length"] = st.wrong_length;
    j["unknown_index"] = st.unknown_index;
    j["malformed_lines"] = bus.counters().malformed;
    j["first_malformed"] = std::string(bus.first_malformed());
    j["error_frames"] = bus.counters().error_frames;
    j["bus_off_events"] = st.bus_off_events;
    j["duration_s"] = last - first;
    j["protocol"] = settings.driver.protocol == fw::BaseProtocol::Lynx ? "lynx" : "puma";
    print_json(j);
  } else {
    std::printf("odometry over %.2f s, %llu updates, %.3f m travelled\n", last - first,
                static_cast<unsigned long long>(odom.updates()), odom.distance_m());
    std::printf("final pose: x %.4f m, y %.4f m, yaw %.4f rad (sd x %.3f m, y %.3f m, yaw %.4f rad)\n",
                odom.pose().x, odom.pose().y, odom.pose().yaw, std::sqrt(odom.covariance()(0, 0)),
                std::sqrt(odom.covariance()(1, 1)), std::sqrt(odom.covariance()(2, 2)));
    std::printf("faults seen: %s; frames %llu, ignored %llu, wrong length %llu, malformed lines %llu\n",
                drivers::describe_faults(faults_seen, buf), static_cast<unsigned long long>(st.frames),
                static_cast<unsigned long long>(st.ignored), static_cast<unsigned long long>(st.wrong_length),
                static_cast<unsigned long long>(bus.counters().malformed));
  }
  if (bus.counters().malformed > 0)
    warn(name, std::to_string(bus.counters().malformed) + " malformed lines skipped (" + std::string(bus.first_malformed()) +
                   (bus.counters().malformed > drivers::CandumpBus::kMalformedNamed ? "; ..." : "") + ")");
  else if (!bus.message().empty())
    warn(name, bus.message());
  if (odom.stamp_s() < last - kOdometryTailS) {
    std::snprintf(buf.data(), buf.size(), "the odometry ends at %.3f s of the log's %.3f s: the pose is where it was then",
                  odom.stamp_s() - first, last - first);
    std::string message = buf.data();
    if (faults_seen) message += std::string(" (faults: ") + drivers::describe_faults(faults_seen, buf) + ")";
    warn(name, message);
  }
  return kExitOk;
}

}  // namespace

void add_odom_command(CLI::App& root, CommandList& commands) {
  auto o = std::make_shared<OdomOptions>();
  CLI::App* app = root.add_subcommand("odom", "Wheel odometry from a base log (candump://FILE)");
  app->add_option("source", o->source, "Base log: candump://FILE or FILE (can-utils candump -l format)")->required();
  app->add_option("--protocol", o->protocol, "lynx (Husky A300, default) or puma (A200 motor bus)")
      ->check(CLI::IsMember({"lynx", "puma"}));
  app->add_option("--config", o->config, "Base settings YAML (default: config/husky_a300.yaml or husky_a200.yaml)");
  app->add_option("--wheel-radius", o->wheel_radius, "Wheel radius, m")->check(CLI::Range(0.01, 2.0));
  app->add_option("--track", o->track, "Track (distance between left and right wheels), m")->check(CLI::Range(0.05, 5.0));
  app->add_option("--track-multiplier", o->track_multiplier, "Skid-steer effective track / track")
      ->check(CLI::Range(0.5, 5.0));
  app->add_flag("--json", o->json, "Print one JSON object");
  commands.push_back({app, [o] { return run_odom(*o); }});
}

}  // namespace tnr::tools
