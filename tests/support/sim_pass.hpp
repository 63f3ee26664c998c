#pragma once
// A simulated pass (`tnr sim` files) loaded in-process for the teach/repeat tests and
// benchmarks: the scans through the real decode path, the ground truth as odometry, and an
// in-memory map that TeachMapper fills and RepeatLocaliser reads.
#include <Eigen/Geometry>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "tnr/firmware_iface/scan.hpp"
#include "tnr/localisation/odometry_track.hpp"
#include "tnr/localisation/repeat_localiser.hpp"
#include "tnr/localisation/teach_mapper.hpp"

namespace tnr::test {

struct SimPass {
  std::vector<std::unique_ptr<fw::Scan>> scans;
  std::vector<loc::OdometrySample> truth;  // base poses from groundtruth.csv (t, x, y, yaw)
};

// Decodes DIR/lidar.pcap with the shipped hdl32e.yaml and reads DIR/groundtruth.csv.
SimPass load_sim_pass(const std::filesystem::path& dir, const std::filesystem::path& config_dir);

// Feeds the truth up to time t (plus 50 ms) into `track` as if it were the odometry.
void feed_truth(const SimPass& pass, std::size_t& next, double t, loc::OdometryTrack& track);

// The sim's lidar extrinsic (config/husky_a300.yaml): 5 cm forward, 62 cm up.
Eigen::Isometry3d sim_base_from_sensor();

class MemoryMap final : public loc::LocalMapSource {
 public:
  std::size_t node_count() const override { return poses.size(); }
  std::uint32_t node_id(std::size_t i) const override { return static_cast<std::uint32_t>(i); }
  Eigen::Isometry3d node_pose(std::size_t i) const override { return poses[i]; }
  bool load(std::size_t i, mapping::FeatureCloud& out, std::string& error) override;
  // Copies the node TeachMapper just made.
  void add(const loc::TeachNode& node);
  std::vector<Eigen::Vector2d> path() const;
  std::vector<Eigen::Isometry3d> poses;
  std::vector<mapping::FeatureCloud> clouds;
  std::vector<double> times;
};

}  // namespace tnr::test
