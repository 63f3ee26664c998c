#include "tnr/map_sources.hpp"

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
    // Live: the base reports at 50 Hz, so 0.1 s covers any scan; a capture waits for its reader.
    if (!feed_.cover(scan.info().end_time_s, track_, live_ ? 0.1 : 30.0)) {
      ++without_odometry;
      return;
    }
    on_scan_(scan, track_);
  }
  std::uint64_t without_odometry = 0;

 private:
  OdometryFeed& feed_;
  loc::OdometryTrack track_;
  bool live_;
  const std::function<void(const fw::Scan&, const loc::OdometryTrack&)>& on_scan_;
};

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
