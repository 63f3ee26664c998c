#pragma once
// Shared by `tnr teach` and `tnr repeat`: one pass over a lidar source and a base source, scans
// handed to a callback with the odometry that covers them; and the map store seen as the
// repeat localiser's LocalMapSource.
#include <functional>
#include <memory>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "tnr/base_settings.hpp"
#include "tnr/capture_decode.hpp"
#include "tnr/lidar_settings.hpp"
#include "tnr/localisation/odometry_track.hpp"
#include "tnr/localisation/repeat_localiser.hpp"
#include "tnr/mapping/map_store.hpp"
#include "tnr/teach_repeat_settings.hpp"

namespace tnr::tools {

// A source URI names a recording (replayed as fast as it can be read) rather than a live device.
bool is_capture_uri(const std::string& uri);

struct PassResult {
  CaptureSummary lidar;
  std::uint64_t odometry_samples = 0, scans_without_odometry = 0;
  std::uint32_t base_faults = 0;
  std::uint64_t base_malformed_lines = 0;  // of a base log: skipped, the first few named below
  std::string base_first_malformed;
  std::string error;  // why the pass could not run (bad source), or empty
  bool bad_input = false;
  bool stopped = false;  // `stop` ended it (Ctrl-C / SIGTERM in teach and repeat)
  // Why the pass did not cover its whole input, and where: a capture record damaged or cut off,
  // the base source failing, the odometry ending while the lidar went on, a replay stopped by a
  // signal. Empty when it did (a live pass ended by a signal is whole: that is how one ends).
  std::string incomplete;
  bool complete() const noexcept { return incomplete.empty(); }
};

// A lidar that runs on this long past the last odometry has lost its odometry (shorter: the two
// recordings were stopped a moment apart).
inline constexpr double kOdometryTailS = 1.0;

// The three files a pass reads (teach_repeat.yaml naming icp.yaml and elevation.yaml, the
// HDL-32E's, the base's); empty paths take the shipped ones. Throws config::ConfigError naming
// the file and key.
struct PassSettings {
  TeachRepeatSettings teach_repeat;
  LidarSettings lidar;
  BaseSettings base;
};
PassSettings load_pass_settings(const std::string& teach_repeat_config, const std::string& lidar_config,
                                const std::string& base_config);

struct PassOptions {
  std::size_t odometry_capacity = 4096;
  // Captures: 0 = as fast as they can be read, 1 = at their recorded pace (a replay that behaves
  // like the live robot, e.g. to test Ctrl-C). Live sources ignore it.
  double replay_speed = 0.0;
  // Polled between scans and while a live source is silent: true ends the pass cleanly.
  std::function<bool()> stop;
};

// Runs the pass: `on_scan(scan, odometry)` for each assembled scan, after the base has reported
// past its end (scans the odometry never covers are counted and skipped).
PassResult run_pass(const std::string& lidar_uri, const LidarSettings& lidar, const std::string& base_uri,
                    const BaseSettings& base, const PassOptions& options,
                    const std::function<void(const fw::Scan&, const loc::OdometryTrack&)>& on_scan);

// The base driver's fault bits by name ("feedback_lost", ...), for the JSON summaries.
nlohmann::json fault_names(std::uint32_t faults);
// Stderr lines for what a pass survived but a user must know, one per kind: lidar packets
// dropped, missing or with a jumping clock, scans skipped without odometry, the faults the
// base's watchdogs raised (a replayed robot would have stopped for each), a base log's
// malformed lines. Each is also a JSON field.
void warn_pass_inputs(std::string_view command, const PassResult& pass);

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
