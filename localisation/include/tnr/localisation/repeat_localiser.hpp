#pragma once
// The repeat pass (seed 000's assumption: the robot localises against the node *behind* it):
// per scan, ICP of the de-skewed, classified scan against the current node's local map, from
// the odometry prior; an acceptance test (ICP status, inlier ratio, residual, and the jump
// from the prior); node switching as the robot passes the next node; and the lost state when
// scans keep being rejected (docs/DESIGN.md watchdog: rejected for 0.5 s => stop).
//
// Initialisation and re-acquisition accept a jump up to the tolerance ellipsoid the map was
// pruned for (seed 000 eq. 1 semi-axes x, y, theta): inside it the pruned map is known to
// localise, outside it nothing is promised, so a larger correction is refused, not believed.
#include <Eigen/Geometry>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string_view>
#include <vector>

#include "tnr/firmware_iface/scan.hpp"
#include "tnr/localisation/icp.hpp"
#include "tnr/localisation/local_map_builder.hpp"
#include "tnr/localisation/odometry_track.hpp"
#include "tnr/localisation/taught_path.hpp"

namespace tnr::loc {

class NodePrefetcher;

struct RepeatConfig {
  double min_inlier_ratio = 0.8;
  double max_residual_m = 0.25;
  double max_jump_m = 0.3;          // tracking: ICP vs the odometry prior
  double max_jump_rad = 0.1;        // ... in heading (about the sensor's z: what odometry measures)
  // ... in tilt (pitch and roll, which wheel odometry does not see: a robot that tips onto a
  // ramp turns its z by the ramp's slope within a scan or two, and the ground pins the tilt).
  double max_jump_tilt_rad = 0.35;
  // Initial / re-acquisition tolerance (the prune ellipsoid, seed 000 eq. 1).
  double acquire_x_m = 1.5, acquire_y_m = 0.75, acquire_theta_rad = 0.18;
  double lost_after_s = 0.5;        // rejected this long: lost
  int reacquire_scans = 3;          // accepted scans in a row to leave the lost state
  // The next node is prepared on a background thread (NodePrefetcher). Live, a switch whose
  // node is not ready yet is deferred to a later scan (the current node is still behind the
  // robot); a replay waits for it, so that a replay is deterministic.
  bool wait_for_next_node = false;
  // A closed route (its end is its start), driven round lap after lap: past the last node the
  // next is node 0 again, and the along-track starts over (RepeatStep::lap counts the wraps).
  bool closed_route = false;
};

enum class RepeatState : std::uint8_t {
  Localised,  // this scan's ICP was accepted
  Rejected,   // rejected, dead reckoning on odometry (not yet lost)
  Lost,       // rejected for lost_after_s or more: the robot must stop
};
std::string_view to_string(RepeatState s) noexcept;

// The taught map as repeat sees it: node poses and the source of their local maps.
class LocalMapSource {
 public:
  virtual ~LocalMapSource() = default;
  virtual std::size_t node_count() const = 0;
  virtual std::uint32_t node_id(std::size_t index) const = 0;
  virtual Eigen::Isometry3d node_pose(std::size_t index) const = 0;  // T_map_node (sensor at the node)
  // Loads node `index`'s local map into `out`; false (and `error`) when it cannot.
  virtual bool load(std::size_t index, mapping::FeatureCloud& out, std::string& error) = 0;
};

struct RepeatStep {
  double time_s = 0;
  RepeatState state = RepeatState::Rejected;
  bool localised = false;
  std::size_t node_index = 0;
  std::uint32_t node_id = 0;
  Eigen::Isometry3d T_node_sensor = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d T_map_sensor = Eigen::Isometry3d::Identity();
  TrackCoordinates track;
  IcpResult icp;
  std::string_view reason;  // why rejected (static text), empty when localised
  bool switched_node = false;
  std::uint32_t lap = 0;  // wraps past the last node so far (closed_route)
};

struct RepeatCounters {
  std::uint64_t scans = 0, localised = 0, rejected = 0, lost = 0, node_switches = 0, load_failures = 0;
  std::uint64_t switches_deferred = 0;  // scans on which the next node was not ready yet
  std::uint64_t laps = 0;               // wraps from the last node to node 0 (closed_route)
};

class RepeatLocaliser {
 public:
  RepeatLocaliser(const RepeatConfig& config, const IcpConfig& icp, const LocalMapConfig& local_map,
                  const mapping::ElevationMapConfig& elevation, const Eigen::Isometry3d& base_from_sensor,
                  std::size_t scan_capacity, LocalMapSource& map, TaughtPath path);

  // Loads the first node (waiting for it) and starts preparing the next one; false (and error)
  // when the map cannot be used. Only the prefetcher's thread reads the map.
  bool start(std::string& error);
  RepeatStep on_scan(const fw::Scan& scan, const OdometryTrack& odometry) noexcept;
  ~RepeatLocaliser();
  const RepeatCounters& counters() const noexcept { return counters_; }
  // The last scan's points, de-skewed into the sensor frame at the scan's end (all of them, not
  // downsampled), and the rolling elevation map (seed 002) they were fused into, in the map
  // frame. The closed loop's obstacle rule classes them by the map's cells.
  std::span<const Eigen::Vector3f> last_points() const noexcept { return {deskewed_.data(), last_points_}; }
  const mapping::ElevationMap& elevation() const noexcept { return builder_.elevation(); }

 private:
  bool within_acquire(const Eigen::Isometry3d& jump) const noexcept;
  // A jump (prior -> accepted pose) that leaves the elevation map fused at the prior unusable:
  // 5 cm in height or 2 deg of tilt reclass flat ground, 0.15 m sideways smears a wall.
  static constexpr double kElevationResetZM = 0.05, kElevationResetM = 0.15, kElevationResetTiltRad = 0.035;
  static bool elevation_off(const Eigen::Isometry3d& jump) noexcept;
  // The node after `index` (node_count() when there is none: the route's end).
  std::size_t next_node(std::size_t index) const noexcept;
  void switch_nodes(RepeatStep& step) noexcept;

  RepeatConfig config_;
  Eigen::Isometry3d base_from_sensor_;
  LocalMapSource& map_;
  TaughtPath path_;
  double along_track_ = 0;  // the last one reported: the next is sought near it (locate_near)
  LocalMapBuilder builder_;
  IcpTarget target_;
  Icp icp_;
  IcpConfig icp_config_;
  std::unique_ptr<NodePrefetcher> prefetcher_;
  std::vector<Eigen::Vector3f> deskewed_;
  std::size_t last_points_ = 0;  // of deskewed_, from the last scan
  RepeatCounters counters_;
  std::size_t node_ = 0;
  bool started_ = false, have_pose_ = false, acquiring_ = true;
  bool dead_reckoning_ = false;  // the odometry has been followed since the first scan
  Eigen::Isometry3d T_node_last_ = Eigen::Isometry3d::Identity();
  // The last localised pose (the start before any), dead-reckoned since: acquisition's reference.
  Eigen::Isometry3d T_node_anchor_ = Eigen::Isometry3d::Identity();
  double last_time_s_ = 0, rejected_since_s_ = -1;
  int accepted_in_row_ = 0;
  std::uint64_t seed_ = 1;
};

}  // namespace tnr::loc
