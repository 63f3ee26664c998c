#pragma once
// Shared by `tnr teach` and `tnr repeat`: one pass over a lidar source and a base source, scans
// handed to a callback with the odometry that covers them; and the map store seen as the
// repeat localiser's LocalMapSource.
#include <functional>
#include <memory>
#include <string>

#include "tnr/base_settings.hpp"
#include "tnr/capture_decode.hpp"
#include "tnr/lidar_settings.hpp"
#include "tnr/localisation/odometry_track.hpp"
#include "tnr/localisation/repeat_localiser.hpp"
#include "tnr/mapping/map_store.hpp"

namespace tnr::tools {

// A source URI names a recording (replayed as fast as it can be read) rather than a live device.
bool is_capture_uri(const std::string& uri);

struct PassResult {
  CaptureSummary lidar;
  std::uint64_t odometry_samples = 0, scans_without_odometry = 0;
  std::uint32_t base_faults = 0;
  std::string error;  // why the pass could not run (bad source), or empty
  bool bad_input = false;
  bool stopped = false;  // Ctrl-C / SIGTERM
};

// Runs the pass: `on_scan(scan, odometry)` for each assembled scan, after the base has reported
// past its end (scans the odometry never covers are counted and skipped).
PassResult run_pass(const std::string& lidar_uri, const LidarSettings& lidar, const std::string& base_uri,
                    const BaseSettings& base, std::size_t odometry_capacity,
                    const std::function<void(const fw::Scan&, const loc::OdometryTrack&)>& on_scan);

// The sensor's pose on the base as a transform (x y z roll pitch yaw).
Eigen::Isometry3d extrinsic_transform(const std::array<double, 6>& xyzrpy);

// The store as repeat reads it: the node index and poses up front, local maps on demand.
class StoreMapSource final : public loc::LocalMapSource {
 public:
  explicit StoreMapSource(mapping::MapReader& reader) : reader_(reader) {}
  std::size_t node_count() const override { return reader_.nodes().size(); }
  std::uint32_t node_id(std::size_t i) const override { return reader_.nodes()[i].id; }
  Eigen::Isometry3d node_pose(std::size_t i) const override { return reader_.nodes()[i].pose; }
  bool load(std::size_t i, mapping::FeatureCloud& out, std::string& error) override;

 private:
  mapping::MapReader& reader_;
  mapping::MapNode scratch_;
};

}  // namespace tnr::tools
