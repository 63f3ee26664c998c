// tnr demo: the main job on a built-in default: a simulated route (the hallway), taught and
// repeated 0.5 m to the left, each pass decoded and its odometry checked against the ground
// truth. (Teach mapping, pruning and repeat localisation join it as their issues land.)
// `tnr demo --capture FILE` decodes a real capture instead and prints one line per scan.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <memory>
#include <vector>

#include "tnr/capture_decode.hpp"
#include "tnr/cli_support.hpp"
#include "tnr/base_bus.hpp"
#include "tnr/config/config_file.hpp"
#include "tnr/odom_replay.hpp"
#include "tnr/simulate.hpp"
#include "route_sim.hpp"
#include "world.hpp"

namespace tnr::tools {
namespace {

struct DemoOptions {
  std::string capture;  // empty: the simulated route
  std::string config;
  std::string out;      // empty: a fresh temporary folder (kept, and printed)
  std::string world = "hallway";
  bool json = false;
};

struct ScanLine {
  fw::ScanInfo info;
  std::size_t points = 0;
  double min_z = 0, max_z = 0;
};

class SummarySink final : public drivers::ScanSink {
 public:
  void on_scan(fw::Scan& scan) override {
    ScanLine l{scan.info(), scan.size(), 0, 0};
    if (!scan.empty()) {
      l.min_z = l.max_z = scan.z()[0];
      for (float z : scan.z()) {
        l.min_z = std::min<double>(l.min_z, z);
        l.max_z = std::max<double>(l.max_z, z);
      }
    }
    lines.push_back(l);
  }
  std::vector<ScanLine> lines;
};

int run_capture_demo(const DemoOptions& o) {
  const char* name = "demo";
  LidarSettings settings;
  try {
    settings = load_lidar_settings(config_path(o.config, "hdl32e.yaml"), default_config_dir());
  } catch (const config::ConfigError& e) {
    return fail(name, kExitUsage, e.what());
  }
  SummarySink sink;
  CaptureSummary summary;
  std::string error;
  bool bad_input = false;
  if (!decode_capture(o.capture, settings, 0.0, sink, summary, error, bad_input))
    return fail(name, bad_input ? kExitUsage : kExitRuntime, error);

  if (o.json) {
    nlohmann::json j = to_json(summary);
    j["capture"] = o.capture;
    nlohmann::json scans = nlohmann::json::array();
    for (const ScanLine& l : sink.lines)
      scans.push_back({{"index", l.info.sequence},
                       {"points", l.points},
                       {"complete", l.info.complete()},
                       {"start_time_s", l.info.start_time_s},
                       {"duration_s", l.info.end_time_s - l.info.start_time_s},
                       {"first_azimuth_deg", l.info.first_azimuth * 0.01},
                       {"last_azimuth_deg", l.info.last_azimuth * 0.01},
                       {"gaps", l.info.gaps},
                       {"end", fw::to_string(l.info.end)}});
    j["per_scan"] = scans;
    std::cout << j.dump(2) << '\n';
    return kExitOk;
  }
  std::printf("tnr demo: decoding %s\n", o.capture.c_str());
  std::printf("(teach, prune and repeat on a simulated route come with the later issues)\n\n");
  std::printf("%5s %8s %9s %10s %9s %9s %9s %5s %6s  %s\n", "scan", "points", "complete", "duration", "az_first",
              "az_last", "z_range", "gaps", "pkts", "ended by");
  for (const ScanLine& l : sink.lines)
    std::printf("%5llu %8zu %9s %8.1fms %8.2f° %8.2f° %8.1fm %5u %6u  %s\n",
                static_cast<unsigned long long>(l.info.sequence), l.points, l.info.complete() ? "yes" : "no",
                (l.info.end_time_s - l.info.start_time_s) * 1e3, l.info.first_azimuth * 0.01,
                l.info.last_azimuth * 0.01, l.max_z - l.min_z, l.info.gaps, l.info.packets, fw::to_string(l.info.end));
  const auto& a = summary.assembler;
  std::printf("\n%llu scans (%llu complete), %llu points from %llu data packets and %llu position packets in %.3f s",
              static_cast<unsigned long long>(a.scans), static_cast<unsigned long long>(a.complete_scans),
              static_cast<unsigned long long>(a.points), static_cast<unsigned long long>(summary.source.data_packets),
              static_cast<unsigned long long>(summary.source.position_packets), summary.seconds);
  std::printf(" (%.1f M points/s)\n", summary.seconds > 0 ? a.points / summary.seconds * 1e-6 : 0.0);
  if (summary.position.nmea_ok > 0) {
    const auto& g = summary.position.gprmc;
    std::printf("GPS: %s fix at %.5f, %.5f, %.1f m/s\n", g.valid_fix ? "valid" : "no", g.latitude_deg,
                g.longitude_deg, g.speed_m_s);
  }
  if (summary.source.truncated) std::printf("warning: %s\n", summary.message.c_str());
  return kExitOk;
}

class CountingSink final : public drivers::ScanSink {
 public:
  void on_scan(fw::Scan& scan) override {
    ++scans;
    complete += scan.info().complete();
    points += scan.size();
  }
  std::uint64_t scans = 0, complete = 0, points = 0;
};

struct PassSummary {
  nlohmann::json meta;
  CaptureSummary capture;
  CountingSink scans;
  double odom_x = 0, odom_y = 0, odom_yaw = 0, truth_x = 0, truth_y = 0, truth_yaw = 0;
  double cross_track = 0;  // mean signed distance of the true path from the route (m, left +)
  std::uint32_t faults = 0;
};

// One pass over groundtruth.csv: its first and last rows, and the mean cross-track error.
bool read_truth(const std::filesystem::path& file, const std::vector<sim::Waypoint>& route, std::array<double, 7>& first,
                std::array<double, 7>& last, double& mean_cross_track) {
  std::FILE* f = std::fopen(file.c_str(), "r");
  if (!f) return false;
  char line[256];
  long n = 0;
  double sum = 0;
  std::array<double, 7> row{};
  while (std::fgets(line, sizeof line, f)) {  // the header does not scan as numbers
    if (std::sscanf(line, "%lf,%lf,%lf,%lf,%lf,%lf,%lf", &row[0], &row[1], &row[2], &row[3], &row[4], &row[5], &row[6]) != 7)
      continue;
    if (n++ == 0) first = row;
    last = row;
    sum += sim::cross_track(route, row[1], row[2]);
  }
  std::fclose(f);
  mean_cross_track = n ? sum / static_cast<double>(n) : 0;
  return n > 0;
}

int run_pass(const DemoOptions& o, const std::filesystem::path& dir, const char* pass, double offset,
             const LidarSettings& lidar, const BaseSettings& base, PassSummary& out) {
  SimRequest req;
  req.world = o.world;
  req.pass = pass;
  req.offset = offset;
  req.seed = 1;
  req.out = dir.string();
  req.config = o.config;
  std::string error;
  if (const int code = simulate_route_files(req, out.meta, error); code != kExitOk) return fail("demo", code, error);
  bool bad = false;
  if (!decode_capture((dir / "lidar.pcap").string(), lidar, 0.0, out.scans, out.capture, error, bad))
    return fail("demo", kExitRuntime, error);
  drivers::CanOpenResult bus = open_base_bus("candump://" + (dir / "base.candump").string(), base, 0.0);
  if (!bus.bus) return fail("demo", kExitRuntime, bus.error);
  OdomReplay replay(base);
  if (!replay.run(*bus.bus)) return fail("demo", kExitRuntime, std::string(bus.bus->message()));
  out.faults = replay.faults_seen;
  const auto& p = replay.driver.odometry().pose();
  out.odom_x = p.x;
  out.odom_y = p.y;
  out.odom_yaw = p.yaw;
  std::array<double, 7> a{}, b{};
  const sim::World world = sim::World::load(out.meta["world_file"].get<std::string>(), req.seed, req.seed);
  if (!read_truth(dir / "groundtruth.csv", world.route(), a, b, out.cross_track))
    return fail("demo", kExitRuntime, "no ground truth in " + dir.string());
  // The truth's end, in the frame of its start (odometry starts at the origin, x forward).
  const double dx = b[1] - a[1], dy = b[2] - a[2], c = std::cos(a[6]), s = std::sin(a[6]);
  out.truth_x = c * dx + s * dy;
  out.truth_y = -s * dx + c * dy;
  out.truth_yaw = std::remainder(b[6] - a[6], 2 * M_PI);
  return kExitOk;
}

int run_demo(const DemoOptions& o) {
  if (!o.capture.empty()) return run_capture_demo(o);
  const char* name = "demo";
  LidarSettings lidar;
  BaseSettings base;
  try {
    lidar = load_lidar_settings(config_path("", "hdl32e.yaml"), default_config_dir());
    base = load_base_settings(config_path(o.config, "husky_a300.yaml"));
  } catch (const config::ConfigError& e) {
    return fail(name, kExitUsage, e.what());
  }
  std::filesystem::path root = o.out;
  if (root.empty()) {
    std::string tmpl = (std::filesystem::temp_directory_path() / "tnr-demo-XXXXXX").string();
    if (!::mkdtemp(tmpl.data())) return fail(name, kExitRuntime, "cannot create a temporary folder");
    root = tmpl;
  }
  struct Pass {
    const char* name;
    double offset;
    PassSummary s;
  };
  std::array<Pass, 2> passes{{{"teach", 0.0, {}}, {"repeat", 0.5, {}}}};
  for (Pass& p : passes) {
    if (const int code = run_pass(o, root / p.name, p.name, p.offset, lidar, base, p.s); code != kExitOk) return code;
  }
  if (o.json) {
    nlohmann::json j;
    j["world"] = o.world;
    j["out"] = root.string();
    for (const Pass& p : passes) {
      std::array<char, 128> buf{};
      j[p.name] = {{"meta", p.s.meta},
                   {"scans", p.s.scans.scans},
                   {"complete_scans", p.s.scans.complete},
                   {"points", p.s.scans.points},
                   {"dropped", p.s.capture.dropped()},
                   {"odometry", {{"x", p.s.odom_x}, {"y", p.s.odom_y}, {"yaw", p.s.odom_yaw}}},
                   {"truth", {{"x", p.s.truth_x}, {"y", p.s.truth_y}, {"yaw", p.s.truth_yaw}}},
                   {"cross_track_m", p.s.cross_track},
                   {"faults", drivers::describe_faults(p.s.faults, buf)}};
    }
    std::cout << j.dump(2) << '\n';
    return kExitOk;
  }
  std::printf("tnr demo: a Husky with an HDL-32E on the simulated %s route (files in %s)\n", o.world.c_str(),
              root.c_str());
  std::printf("(teach mapping, pruning and repeat localisation join this demo as their issues land)\n\n");
  std::printf("%-7s %7s %12s %8s %7s %9s %7s %10s %22s %22s %8s\n", "pass", "offset", "cross-track", "seconds",
              "metres", "packets", "scans", "points", "odometry end (x, y)", "truth end (x, y)", "drift");
  for (const Pass& p : passes) {
    const auto& s = p.s;
    std::printf("%-7s %6.2fm %11.2fm %7.1fs %6.1fm %9llu %7llu %10llu %10.2f, %6.2f m   %10.2f, %6.2f m   %6.3fm\n",
                p.name, p.offset, s.cross_track, s.meta["seconds"].get<double>(), s.meta["distance_m"].get<double>(),
                static_cast<unsigned long long>(s.capture.source.data_packets),
                static_cast<unsigned long long>(s.scans.scans), static_cast<unsigned long long>(s.scans.points),
                s.odom_x, s.odom_y, s.truth_x, s.truth_y, std::hypot(s.odom_x - s.truth_x, s.odom_y - s.truth_y));
  }
  std::printf("\nboth passes decoded with nothing dropped: %s; base faults: teach %s, repeat %s\n",
              passes[0].s.capture.dropped() + passes[1].s.capture.dropped() == 0 ? "yes" : "NO",
              passes[0].s.faults ? "some" : "none", passes[1].s.faults ? "some" : "none");
  return kExitOk;
}

}  // namespace

void add_demo_command(CLI::App& root, CommandList& commands) {
  auto o = std::make_shared<DemoOptions>();
  CLI::App* app = root.add_subcommand("demo", "Run the main job on the built-in default and print a summary");
  app->add_option("--capture", o->capture, "Decode this real capture instead (e.g. " TNR_DEMO_CAPTURE ")");
  app->add_option("--world", o->world, "The simulated world")->capture_default_str();
  app->add_option("--out", o->out, "Where the passes' files go (default: a new temporary folder)");
  app->add_option("--config", o->config, "With --capture: lidar settings YAML; else base settings YAML");
  app->add_flag("--json", o->json, "Print the summary as JSON");
  commands.push_back({app, [o] { return run_demo(*o); }});
}

}  // namespace tnr::tools
