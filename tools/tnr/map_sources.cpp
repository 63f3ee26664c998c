#include "tnr/map_sources.hpp"

#include <cmath>
#include <cstdio>

#include "tnr/base_bus.hpp"
#include "tnr/cli_support.hpp"
#include "tnr/odometry_feed.hpp"

namespace tnr::tools {

bool is_capture_uri(const std::string& uri) {
  return uri.find("://") == std::string::npos || uri.rfind("pcap://", 0) == 0 || uri.rfind("candump://", 0) == 0;
}

Eigen::Isometry3d extrinsic_transform(const std::array<double, 6>& p) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = (Eigen::AngleAxisd(p[5], Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(p[4], Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(p[3], Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  T.translation() = Eigen::Vector3d(p[0], p[1], p[2]);
  return T;
}

namespace {
std::string describe(std::uint32_t faults) {
  std::array<char, 128> buf{};
  return drivers::describe_faults(faults, buf);
}
}  // namespace

nlohmann::json fault_names(std::uint32_t faults) {
  nlohmann::json names = nlohmann::json::array();
  std::array<char, 128> buf{};
  for (std::uint32_t bit = 1; bit != 0 && bit <= drivers::kFaultController; bit <<= 1)
    if (faults & bit) names.push_back(drivers::describe_faults(bit, buf));
  return names;
}

void warn_pass_inputs(std::string_view command, const PassResult& pass) {
  const CaptureSummary& l = pass.lidar;
  if (l.dropped() > 0)
    warn(command, std::to_string(l.dropped()) + " lidar packets dropped as undecodable (the JSON's lidar.dropped_by_reason)");
  if (l.assembler.lost_packets > 0)
    warn(command, "about " + std::to_string(l.assembler.lost_packets) + " lidar packets missing in " +
                      std::to_string(l.assembler.gaps) + " gaps (lost on the network or in the capture)");
  if (l.assembler.clock_jumps > 0)
    warn(command, "the lidar's clock jumped " + std::to_string(l.assembler.clock_jumps) + " times (a long silence or a step back)");
  if (pass.scans_without_odometry > 0)
    warn(command, std::to_string(pass.scans_without_odometry) + " scans had no odometry and were skipped");
  if (pass.base_faults != 0)
    warn(command, "the base's watchdogs raised " + describe(pass.base_faults) + " during the pass (the robot would have stopped)");
  if (pass.base_malformed_lines > 0)
    warn(command, "the base log has " + std::to_string(pass.base_malformed_lines) + " malformed lines, skipped (" +
                      pass.base_first_malformed + (pass.base_malformed_lines > 3 ? "; ..." : "") + ")");
}

PassSettings load_pass_settings(const std::string& teach_repeat_config, const std::string& lidar_config,
                                const std::string& base_config) {
  PassSettings s;
  s.teach_repeat = load_teach_repeat_settings(config_path(teach_repeat_config, "teach_repeat.yaml"));
  s.lidar = load_lidar_settings(config_path(lidar_config, "hdl32e.yaml"), default_config_dir());
  s.base = load_base_settings(config_path(base_config, "husky_a300.yaml"));
  return s;
}

namespace {

class PassSink final : public drivers::ScanSink {
 public:
  PassSink(OdometryFeed& feed, std::size_t capacity, bool live,
           const std::function<void(const fw::Scan&, const loc::OdometryTrack&)>& on_scan)
      : feed_(feed), track_(capacity), live_(live), on_scan_(on_scan) {}
  void on_scan(fw::Scan& scan) override {
    if (scan.empty()) return;
    last_scan_s = scan.info().end_time_s;
    // Live: the base reports at 50 Hz, so 0.1 s covers any scan; a capture waits for its reader.
    if (!feed_.cover(scan.info().end_time_s, track_, live_ ? 0.1 : 30.0)) {
      ++without_odometry;
      return;
    }
    covered_any = true;
    on_scan_(scan, track_);
  }
  // The odometry's last sample, or NaN when there was none.
  double last_odometry_s() const { return track_.empty() ? std::nan("") : track_.latest().t; }
  std::uint64_t without_odometry = 0;
  double last_scan_s = std::nan("");
  bool covered_any = false;

 private:
  OdometryFeed& feed_;
  loc::OdometryTrack track_;
  bool live_;
  const std::function<void(const fw::Scan&, const loc::OdometryTrack&)>& on_scan_;
};

std::string at_time(double t) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "t = %.3f s", t);
  return buf;
}

// Why a pass that ran did not cover its whole input (PassResult::incomplete), or empty.
std::string incomplete_reason(const CaptureSummary& lidar, const PassSink& sink, const std::string& base_error,
                              std::uint32_t base_faults, bool live) {
  const std::string where = std::isfinite(sink.last_scan_s) ? " (last scan ending at " + at_time(sink.last_scan_s) + ")" : "";
  if (lidar.error) return "lidar: " + lidar.message + where;
  if (!live && !lidar.message.empty()) return "lidar capture: " + lidar.message + where;
  if (!live && lidar.stopped) return "the replay was stopped by a signal after " + std::to_string(lidar.source.frames) +
                                     " records" + where;
  if (!base_error.empty()) return "base: " + base_error;
  const double odometry_s = sink.last_odometry_s();
  if (sink.covered_any && sink.last_scan_s - odometry_s > kOdometryTailS)
    return "the odometry ended at " + at_time(odometry_s) + " while the lidar went on to " + at_time(sink.last_scan_s) +
           " (" + std::to_string(sink.without_odometry) + " scans without odometry" +
           (base_faults ? std::string(", the base's watchdogs raised ") + describe(base_faults) : std::string()) + ")";
  return {};
}

}  // namespace

PassResult run_pass(const std::string& lidar_uri, const LidarSettings& lidar, const std::string& base_uri,
                    const BaseSettings& base, const PassOptions& options,
                    const std::function<void(const fw::Scan&, const loc::OdometryTrack&)>& on_scan) {
  PassResult r;
  const std::size_t odometry_capacity = options.odometry_capacity;
  drivers::CanOpenResult bus = open_base_bus(base_uri, base, options.replay_speed);
  if (!bus.bus) {
    r.error = bus.error;
    r.bad_input = true;
    return r;
  }
  const bool live = !is_capture_uri(lidar_uri) || !is_capture_uri(base_uri);
  OdometryFeed feed(std::move(bus.bus), base, odometry_capacity, !live);
  feed.start();
  PassSink sink(feed, odometry_capacity, live, on_scan);
  std::string error;
  bool bad = false;
  const bool ok = decode_capture(lidar_uri, lidar, options.replay_speed, sink, r.lidar, error, bad, options.stop);
  feed.stop();
  r.stopped = r.lidar.stopped;
  if (!ok) {
    r.error = error;
    r.bad_input = bad;
    return r;
  }
  if (!feed.error().empty()) r.error = "base: " + feed.error();
  r.odometry_samples = feed.samples();
  r.scans_without_odometry = sink.without_odometry;
  r.base_faults = feed.faults_seen();
  r.base_malformed_lines = feed.malformed_lines();
  r.base_first_malformed = feed.first_malformed();
  r.incomplete = incomplete_reason(r.lidar, sink, feed.error(), r.base_faults, live);
  return r;
}

bool StoreMapSource::load(std::size_t i, mapping::FeatureCloud& out, std::string& error) {
  const mapping::MapStatus st = reader_.load_node(reader_.nodes()[i].id, scratch_);
  if (!st) {
    error = st.error;
    return false;
  }
  out.clear();
  const auto& m = scratch_.local_map;
  for (std::size_t k = 0; k < m.size(); ++k)
    if (!out.push(m.points()[k], m.classes()[k], m.variances()[k])) break;
  return true;
}

}  // namespace tnr::tools
