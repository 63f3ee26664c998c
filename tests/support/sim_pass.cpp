#include "sim_pass.hpp"

#include <chrono>
#include <cstdio>
#include <fstream>

#include "tnr/drivers/hdl32e_driver.hpp"
#include "tnr/lidar_settings.hpp"

namespace tnr::test {
namespace {

class CollectSink final : public drivers::ScanSink {
 public:
  explicit CollectSink(SimPass& p) : pass_(p) {}
  void on_scan(fw::Scan& scan) override {
    auto copy = std::make_unique<fw::Scan>(scan.capacity());
    copy->swap(scan);
    pass_.scans.push_back(std::move(copy));
  }

 private:
  SimPass& pass_;
};

}  // namespace

SimPass load_sim_pass(const std::filesystem::path& dir, const std::filesystem::path& config_dir) {
  SimPass p;
  const tools::LidarSettings lidar = tools::load_lidar_settings(config_dir / "hdl32e.yaml", config_dir);
  auto opened = drivers::open_lidar_source("pcap://" + (dir / "lidar.pcap").string(), lidar.source);
  if (!opened.source) return p;
  drivers::Hdl32eDriver driver(*opened.source, lidar.decoder, lidar.assembler);
  CollectSink sink(p);
  while (driver.poll(sink, std::chrono::milliseconds(200)) != drivers::DriverStep::EndOfStream) {
  }
  std::ifstream gt(dir / "groundtruth.csv");
  std::string line;
  std::getline(gt, line);
  while (std::getline(gt, line)) {
    double t, x, y, z, r, pi, yaw;
    if (std::sscanf(line.c_str(), "%lf,%lf,%lf,%lf,%lf,%lf,%lf", &t, &x, &y, &z, &r, &pi, &yaw) == 7)
      p.truth.push_back({t, x, y, yaw});
  }
  return p;
}

void feed_truth(const SimPass& pass, std::size_t& next, double t, loc::OdometryTrack& track) {
  while (next < pass.truth.size() && pass.truth[next].t <= t + 0.05) track.push(pass.truth[next++]);
}

Eigen::Isometry3d sim_base_from_sensor() {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(0.05, 0, 0.62);
  return T;
}

bool MemoryMap::load(std::size_t i, mapping::FeatureCloud& out, std::string&) {
  out.clear();
  for (std::size_t k = 0; k < clouds[i].size(); ++k) out.push(clouds[i].points()[k], clouds[i].classes()[k], clouds[i].variances()[k]);
  return true;
}

void MemoryMap::add(const loc::TeachNode& node) {
  poses.push_back(node.T_map_sensor);
  clouds.emplace_back(node.local_map->size());
  const auto& m = *node.local_map;
  for (std::size_t k = 0; k < m.size(); ++k) clouds.back().push(m.points()[k], m.classes()[k], m.variances()[k]);
  times.push_back(node.time_s);
}

std::vector<Eigen::Vector2d> MemoryMap::path() const {
  std::vector<Eigen::Vector2d> p;
  for (const auto& T : poses) p.push_back(T.translation().head<2>());
  return p;
}

}  // namespace tnr::test
