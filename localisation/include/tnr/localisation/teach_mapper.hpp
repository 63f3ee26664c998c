#pragma once
// The teach pass (seed 000, Section II; docs/DESIGN.md "Teach"): each scan, de-skewed by wheel
// odometry, is registered by ICP against the current node's local map with the odometry as
// the prior (scan-to-node ICP odometry); when the robot has moved `node_spacing_m` or turned
// `node_angle_rad` from the node, the scan becomes a new node, linked to the previous one by
// the ICP transform. Seed 000 taught densely (and pruned afterwards): 0.2 m or 5 deg.
//
// One scan at a time, in fixed memory: the scan's buffers, the node's ICP target and the
// workspace are sized by the constructor. A new node's ICP target is built on a TargetBuilder
// thread between that scan and the next (which takes it, waiting only if the build is still
// running), so no scan allocates on the caller's thread, new nodes included. New nodes are
// handed to the caller (on_scan's result points at them), who stores them.
#include <Eigen/Geometry>
#include <cstddef>
#include <cstdint>
#include <string_view>
#include <vector>

#include "tnr/firmware_iface/scan.hpp"
#include "tnr/localisation/gravity_tilt.hpp"
#include "tnr/localisation/icp.hpp"
#include "tnr/localisation/local_map_builder.hpp"
#include "tnr/localisation/odometry_track.hpp"
#include "tnr/localisation/prior_fusion.hpp"
#include "tnr/localisation/target_builder.hpp"

namespace tnr::loc {

struct TeachConfig {
  double node_spacing_m = 0.2;
  double node_angle_rad = 0.0872664626;  // 5 deg
  // The ICP result is trusted only when it agrees with the odometry prior within these and
  // kept this share of its pairs; else the odometry is used for that scan (and counted).
  double max_prior_jump_m = 0.5;
  double max_prior_jump_rad = 0.2;
  double min_inlier_ratio = 0.3;
  bool icp_odometry = true;  // false: odometry alone places the nodes
  bool fuse_prior = true;    // fuse ICP with the odometry increment (prior_fusion.hpp)
  OdometryPriorModel prior;
  GravityTiltConfig gravity;  // the tilt held to the lidar's accelerometers (gravity_tilt.hpp)
};

enum class TeachEvent : std::uint8_t {
  FirstNode,      // the first scan: node 0, at the map origin
  Tracked,        // registered against the current node, no new node
  NewNode,        // registered, and it became a node
  OdometryOnly,   // ICP failed or was rejected: the odometry prior was used
  NoOdometry,     // no odometry covered the scan: skipped
  EmptyScan,      // too few valid points: skipped
};
std::string_view to_string(TeachEvent e) noexcept;

struct TeachStep {
  TeachEvent event = TeachEvent::EmptyScan;
  bool new_node = false;
  double time_s = 0;                                     // the scan's reference time (its end)
  Eigen::Isometry3d T_map_sensor = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d T_node_sensor = Eigen::Isometry3d::Identity();  // relative to the node it was matched to
  IcpResult icp;                                         // when ICP ran
};

// A node as teach makes it: the store copies it out.
struct TeachNode {
  std::uint32_t id = 0;
  double time_s = 0;
  Eigen::Isometry3d T_map_sensor = Eigen::Isometry3d::Identity();
  const mapping::FeatureCloud* local_map = nullptr;  // valid until the next on_scan()
  // The edge from the previous node (absent for node 0).
  Eigen::Isometry3d T_prev_this = Eigen::Isometry3d::Identity();
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Zero();
};

struct TeachCounters {
  std::uint64_t scans = 0, nodes = 0, icp_accepted = 0, odometry_only = 0, skipped = 0;
  std::uint64_t target_waits = 0;  // scans that waited for the new node's target to be built
  std::uint64_t gravity_corrections = 0;  // scans whose tilt was moved towards the accelerometers'
  double distance_m = 0;  // along the node chain
};

class TeachMapper {
 public:
  TeachMapper(const TeachConfig& config, const IcpConfig& icp, const LocalMapConfig& local_map,
              const mapping::ElevationMapConfig& elevation, const Eigen::Isometry3d& base_from_sensor,
              std::size_t scan_capacity);

  // One scan; `odometry` must cover it (push the base's odometry first).
  TeachStep on_scan(const fw::Scan& scan, const OdometryTrack& odometry) noexcept;
  // The node the last on_scan() made (when its step had new_node).
  const TeachNode& last_node() const noexcept { return node_; }
  const TeachCounters& counters() const noexcept { return counters_; }
  const TeachConfig& config() const noexcept { return config_; }

 private:
  TeachConfig config_;
  Eigen::Isometry3d base_from_sensor_;
  LocalMapBuilder builder_;
  IcpTarget target_;            // the current node's, once taken from next_target_
  TargetBuilder next_target_;   // builds a new node's target off this thread
  Icp icp_;
  std::vector<Eigen::Vector3f> deskewed_;
  mapping::FeatureCloud node_cloud_;  // the current node's local map (copied from the builder)
  TeachNode node_;
  TeachCounters counters_;
  bool have_node_ = false;
  // The last scan: its pose relative to the current node, and its time (for the odometry delta).
  GravityTiltInput gravity_input(const fw::Scan& scan, const Eigen::Isometry3d& increment, double dt,
                                 double speed_m_s) const noexcept;
  Eigen::Isometry3d T_node_last_ = Eigen::Isometry3d::Identity();
  double last_time_s_ = 0;
  double last_speed_m_s_ = 0;  // the base's, over the previous scan (gravity's motion gate)
  std::uint64_t seed_ = 1;
};

// The relative motion of the sensor between two instants, from the odometry:
// (odom<-base(t0) * base<-sensor)^-1 * (odom<-base(t1) * base<-sensor).
Eigen::Isometry3d odometry_delta(const OdometryTrack& odometry, const Eigen::Isometry3d& base_from_sensor, double t0,
                                 double t1) noexcept;

// Translation and rotation angle of a transform (for spacing and agreement tests).
double translation_of(const Eigen::Isometry3d& T) noexcept;
double rotation_angle_of(const Eigen::Isometry3d& T) noexcept;
// The rotation split about the sensor's z axis (swing-twist): the heading change (the twist about
// z, which wheel odometry measures) and the tilt (the angle z turns through: pitch and roll,
// which it does not). Both in [0, pi].
double heading_angle_of(const Eigen::Isometry3d& T) noexcept;
double tilt_angle_of(const Eigen::Isometry3d& T) noexcept;

}  // namespace tnr::loc
