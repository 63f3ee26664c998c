// pcap://FILE#N: scan N of a capture, decoded with the shipped (or the given) hdl32e.yaml, as
// a cloud for the offline tools (cloud_files.hpp).
#include <chrono>
#include <exception>

#include "tnr/cloud_text.hpp"
#include "tnr/config_dir.hpp"
#include "tnr/drivers/hdl32e_driver.hpp"
#include "tnr/lidar_settings.hpp"

namespace tnr::tools::cloud_text {
namespace {

class PickScan final : public drivers::ScanSink {
 public:
  explicit PickScan(std::uint64_t want) : want_(want) {}
  void on_scan(fw::Scan& scan) override {
    if (seen_++ != want_) return;
    const auto x = scan.x(), y = scan.y(), z = scan.z();
    cloud.points.reserve(scan.size());
    for (std::size_t i = 0; i < scan.size(); ++i) add_point(cloud, x[i], y[i], z[i]);
    found = true;
  }
  CloudFile cloud;
  bool found = false;
  std::uint64_t seen() const { return seen_; }

 private:
  std::uint64_t want_;
  std::uint64_t seen_ = 0;
};

}  // namespace

CloudFile read_pcap_scan(const std::string& source, const std::string& lidar_config) {
  CloudFile c;
  const std::string rest = source.substr(std::string("pcap://").size());
  const std::size_t hash = rest.rfind('#');
  std::uint64_t want = 0;
  if (hash == std::string::npos || !parse_size(std::string_view(rest).substr(hash + 1), want))
    return c.error = "pcap source needs a scan index: pcap://FILE#N (N from 0)", c;
  const std::string file = rest.substr(0, hash);
  std::string config = lidar_config;
  const std::string shipped_dir = find_config_dir().string();  // the commands' rule (config_dir.hpp)
  if (config.empty()) config = shipped_dir + "/hdl32e.yaml";
  LidarSettings settings;
  try {
    settings = load_lidar_settings(config, shipped_dir);
  } catch (const std::exception& e) {  // config::ConfigError names the file and key
    return c.error = e.what(), c;
  }
  settings.source.replay.speed = 0;  // as fast as possible: this is a file read, not a replay
  drivers::OpenResult opened = drivers::open_lidar_source("pcap://" + file, settings.source);
  if (!opened.source) return c.error = opened.error, c;
  drivers::Hdl32eDriver driver(*opened.source, settings.decoder, settings.assembler);
  PickScan sink(want);
  const auto timeout = std::chrono::milliseconds(static_cast<long>(settings.silence_timeout_s * 1000.0));
  for (;;) {
    const drivers::DriverStep step = driver.poll(sink, timeout);
    if (sink.found) break;
    if (step == drivers::DriverStep::EndOfStream) break;
    if (step == drivers::DriverStep::Error) return c.error = "pcap: " + std::string(opened.source->message()), c;
  }
  if (!sink.found)
    return c.error = "pcap: scan " + std::to_string(want) + " out of range: the capture has " + std::to_string(sink.seen()) + " scans", c;
  sink.cloud.format = "pcap-scan";
  return std::move(sink.cloud);
}

}  // namespace tnr::tools::cloud_text
