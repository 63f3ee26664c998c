// tnr demo: the main job on a built-in default. Until teach/prune/repeat land, it decodes
// the bundled real HDL-32E capture and prints one line per assembled scan.
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <vector>

#include "tnr/capture_decode.hpp"
#include "tnr/cli_support.hpp"
#include "tnr/config/config_file.hpp"

namespace tnr::tools {
namespace {

struct DemoOptions {
  std::string capture = TNR_DEMO_CAPTURE;
  std::string config;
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

int run_demo(const DemoOptions& o) {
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

}  // namespace

void add_demo_command(CLI::App& root, CommandList& commands) {
  auto o = std::make_shared<DemoOptions>();
  CLI::App* app = root.add_subcommand("demo", "Run the main job on the built-in default and print a summary");
  app->add_option("--capture", o->capture, "Capture to decode (default: the bundled real HDL-32E capture)");
  app->add_option("--config", o->config, "Lidar settings YAML (default: config/hdl32e.yaml)");
  app->add_flag("--json", o->json, "Print the summary as JSON");
  commands.push_back({app, [o] { return run_demo(*o); }});
}

}  // namespace tnr::tools
