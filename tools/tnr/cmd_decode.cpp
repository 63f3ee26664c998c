// tnr decode FILE.pcap --out DIR [--format csv|ply] [--min-range M] [--json]
// Decodes a capture into one file per scan, in scan order, partial first and last scans included.
#include <filesystem>
#include <iostream>
#include <memory>

#include "tnr/capture_decode.hpp"
#include "tnr/cli_support.hpp"
#include "tnr/config/config_file.hpp"
#include "tnr/scan_files.hpp"

namespace tnr::tools {
namespace {

struct DecodeOptions {
  std::string input;
  std::string out;
  std::string format = "csv";
  std::string config;
  std::string calibration;
  std::optional<double> min_range, max_range, cut_angle;
  double replay_speed = 0;
  bool json = false;
};

class FileWritingSink final : public drivers::ScanSink {
 public:
  FileWritingSink(std::filesystem::path dir, ScanFileFormat format) : dir_(std::move(dir)), format_(format) {}
  void on_scan(fw::Scan& scan) override {
    if (!error.empty()) return;
    write_scan_file(scan, dir_ / scan_file_name(written, format_), format_, error);
    ++written;
  }
  std::uint64_t written = 0;
  std::string error;

 private:
  std::filesystem::path dir_;
  ScanFileFormat format_;
};

int run_decode(const DecodeOptions& o) {
  const char* name = "decode";
  LidarSettings settings;
  try {
    settings = load_lidar_settings(config_path(o.config, "hdl32e.yaml"), default_config_dir());
    if (!o.calibration.empty()) {
      settings.calibration_file = o.calibration;
      settings.decoder.calibration = load_calibration(o.calibration);
    }
  } catch (const config::ConfigError& e) {
    return fail(name, kExitUsage, e.what());
  }
  if (o.min_range) settings.decoder.min_range_m = *o.min_range;
  if (o.max_range) settings.decoder.max_range_m = *o.max_range;
  if (o.cut_angle) settings.assembler.cut_azimuth_deg = *o.cut_angle;
  if (settings.decoder.max_range_m <= settings.decoder.min_range_m)
    return fail(name, kExitUsage, "--max-range must be greater than --min-range");
  if (o.input.starts_with("udp://"))
    return fail(name, kExitUsage, "decode reads captures (pcap://FILE or FILE); record a live sensor with tnr record");

  std::error_code ec;
  std::filesystem::create_directories(o.out, ec);
  if (ec) return fail(name, kExitRuntime, "cannot create " + o.out + ": " + ec.message());

  FileWritingSink sink(o.out, o.format == "ply" ? ScanFileFormat::Ply : ScanFileFormat::Csv);
  CaptureSummary summary;
  std::string error;
  bool bad_input = false;
  if (!decode_capture(o.input, settings, o.replay_speed, sink, summary, error, bad_input))
    return fail(name, bad_input ? kExitUsage : kExitRuntime, error);
  if (!sink.error.empty()) return fail(name, kExitRuntime, sink.error);

  if (o.json) {
    nlohmann::json j = to_json(summary);
    j["out"] = o.out;
    j["format"] = o.format;
    j["files"] = sink.written;
    print_json(j);
  } else {
    std::cout << "decoded " << summary.source.data_packets << " data packets into " << summary.assembler.scans
              << " scans (" << summary.assembler.complete_scans << " complete), " << summary.assembler.points
              << " points -> " << o.out << '\n'
              << "frames " << summary.source.frames << ", position packets " << summary.source.position_packets
              << ", dropped " << summary.dropped() << ", ignored "
              << summary.source.ignored << ", gaps " << summary.assembler.gaps << " (" << summary.assembler.lost_packets
              << " packets lost)\n";
  }
  if (summary.source.truncated) std::cerr << "tnr decode: warning: " << summary.message << '\n';
  if (summary.error) return fail(name, kExitRuntime, summary.message);
  return kExitOk;
}

}  // namespace

void add_decode_command(CLI::App& root, CommandList& commands) {
  auto o = std::make_shared<DecodeOptions>();
  CLI::App* app = root.add_subcommand("decode", "Decode an HDL-32E capture into one point file per scan");
  app->add_option("capture", o->input, "Capture to read: FILE.pcap, FILE.pcapng or pcap://FILE")->required();
  app->add_option("--out", o->out, "Folder for scan_000000.csv, scan_000001.csv, ...")->required();
  app->add_option("--format", o->format, "csv or ply (binary little-endian)")
      ->check(CLI::IsMember({"csv", "ply"}))
      ->capture_default_str();
  app->add_option("--min-range", o->min_range, "Drop returns closer than M metres (0 keeps every non-zero return)")
      ->check(CLI::Range(0.0, 131.07));
  app->add_option("--max-range", o->max_range, "Drop returns farther than M metres")->check(CLI::Range(0.0, 131.07));
  app->add_option("--cut-angle", o->cut_angle, "Azimuth (deg) where a scan starts")->check(CLI::Range(0.0, 360.0));
  app->add_option("--config", o->config, "Lidar settings YAML (default: config/hdl32e.yaml)");
  app->add_option("--calibration", o->calibration, "Calibration file (ros-drivers YAML or VeloView XML)");
  app->add_option("--replay-speed", o->replay_speed, "0 = as fast as possible, 1 = recorded pace, N = N x")
      ->check(CLI::Range(0.0, 1000.0))
      ->capture_default_str();
  app->add_flag("--json", o->json, "Print one JSON object with the counts on stdout");
  commands.push_back({app, [o] { return run_decode(*o); }});
}

}  // namespace tnr::tools
