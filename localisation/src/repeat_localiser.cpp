#include "tnr/localisation/repeat_localiser.hpp"

#include <cmath>

#include "tnr/localisation/deskew.hpp"
#include "tnr/localisation/node_prefetcher.hpp"
#include "tnr/localisation/teach_mapper.hpp"

namespace tnr::loc {

std::string_view to_string(RepeatState s) noexcept {
  switch (s) {
    case RepeatState::Localised: return "localised";
    case RepeatState::Rejected: return "rejected";
    case RepeatState::Lost: return "lost";
  }
  return "?";
}

RepeatLocaliser::RepeatLocaliser(const RepeatConfig& config, const IcpConfig& icp, const LocalMapConfig& local_map,
                                 const mapping::ElevationMapConfig& elevation, const Eigen::Isometry3d& base_from_sensor,
                                 std::size_t scan_capacity, LocalMapSource& map, TaughtPath path)
    : config_(config),
      base_from_sensor_(base_from_sensor),
      map_(map),
      path_(std::move(path)),
      builder_(local_map, elevation, scan_capacity),
      target_(icp),
      icp_(icp),
      icp_config_(icp),
      deskewed_(scan_capacity),
      seed_(icp.seed) {}

bool RepeatLocaliser::start(std::string& error) {
  if (map_.node_count() == 0) {
    error = "the map has no nodes";
    return false;
  }
  // The first node comes through the prefetcher too (waited for): one place loads and builds.
  prefetcher_ = std::make_unique<NodePrefetcher>(icp_config_, map_);
  std::string_view why;
  if (prefetcher_->take(0, target_, true, why) != PrefetchStatus::Ready) {
    ++counters_.load_failures;
    error = why;
    return false;
  }
  node_ = 0;
  along_track_ = 0;  // the robot sets off from the taught start
  T_node_last_ = Eigen::Isometry3d::Identity();
  T_node_anchor_ = Eigen::Isometry3d::Identity();
  have_pose_ = false;
  dead_reckoning_ = false;
  acquiring_ = true;
  rejected_since_s_ = -1;
  accepted_in_row_ = 0;
  if (next_node(0) < map_.node_count()) prefetcher_->request(next_node(0));
  started_ = true;
  return true;
}

RepeatLocaliser::~RepeatLocaliser() = default;

bool RepeatLocaliser::within_acquire(const Eigen::Isometry3d& jump) const noexcept {
  // Inside the (x, y, theta) ellipsoid, the region LOCALISES was tested on.
  const Eigen::Vector3d t = jump.translation();
  const double yaw = std::atan2(jump.linear()(1, 0), jump.linear()(0, 0));
  const double q = (t.x() / config_.acquire_x_m) * (t.x() / config_.acquire_x_m) +
                   (t.y() / config_.acquire_y_m) * (t.y() / config_.acquire_y_m) +
                   (yaw / config_.acquire_theta_rad) * (yaw / config_.acquire_theta_rad);
  return q <= 1.0 && std::abs(t.z()) <= config_.acquire_y_m;
}

RepeatStep RepeatLocaliser::on_scan(const fw::Scan& scan, const OdometryTrack& odometry) noexcept {
  RepeatStep step;
  step.lap = static_cast<std::uint32_t>(counters_.laps);
  ++counters_.scans;
  const double t = scan.info().end_time_s;
  step.time_s = t;
  step.node_index = node_;
  step.node_id = started_ ? map_.node_id(node_) : 0;
  auto reject = [&](std::string_view why) {
    step.reason = why;
    step.localised = false;
    if (rejected_since_s_ < 0) rejected_since_s_ = t;
    accepted_in_row_ = 0;
    const bool lost = t - rejected_since_s_ >= config_.lost_after_s || !have_pose_;
    step.state = lost ? RepeatState::Lost : RepeatState::Rejected;
    if (lost) acquiring_ = true;
    lost ? ++counters_.lost : ++counters_.rejected;
  };
  if (!started_) {
    reject("not started");
    return step;
  }
  last_points_ = 0;
  if (odometry.empty()) {
    reject("no odometry");
    return step;
  }
  const DeskewStats ds = deskew_scan(scan, odometry, base_from_sensor_, t, deskewed_);
  last_points_ = ds.points;
  // The prior: the last pose moved by the odometry since (identity at the first scan: the robot
  // sets off from the taught start, within the acquisition ellipsoid). Dead reckoning runs from
  // that first scan whether or not ICP has been accepted yet: a robot that stayed "at the start"
  // until a scan matched would take a scan from 13 m down a corridor that looks like the start
  // for the start (the hallway at 2 m off the path did).
  const Eigen::Isometry3d delta =
      dead_reckoning_ ? odometry_delta(odometry, base_from_sensor_, last_time_s_, t) : Eigen::Isometry3d::Identity();
  const Eigen::Isometry3d prior = T_node_last_ * delta;
  // Acquisition is judged against the last *localised* pose (or the start) moved by the
  // odometry, not against the last accepted one: a scan accepted while re-acquiring is not yet
  // believed, and judged from it, a run of partial re-acquisitions could walk the pose any
  // distance, one ellipsoid at a time (the hallway at 2 m off the path ended 17 deg and 1.5 m
  // off that way).
  const Eigen::Isometry3d anchor = T_node_anchor_ * delta;
  last_time_s_ = t;
  dead_reckoning_ = true;
  T_node_last_ = prior;  // dead reckoning unless ICP is accepted below
  step.T_node_sensor = prior;
  step.T_map_sensor = map_.node_pose(node_) * prior;
  if (ds.points < 100) {
    reject("too few points in the scan");
  } else {
    const mapping::FeatureCloud& cloud = builder_.build({deskewed_.data(), ds.points}, step.T_map_sensor);
    step.icp = icp_.align(target_, cloud, prior, seed_++);
    const IcpResult& r = step.icp;
    const Eigen::Isometry3d jump = prior.inverse() * r.T_target_source;
    if (r.status != IcpStatus::Converged && r.status != IcpStatus::MaxIterations) {
      reject(to_string(r.status));
    } else if (r.inlier_ratio < config_.min_inlier_ratio) {
      reject("inlier ratio below the minimum");
    } else if (r.residual > config_.max_residual_m) {
      reject("residual above the maximum");
    } else if (acquiring_ ? !within_acquire(anchor.inverse() * r.T_target_source)
                          : (translation_of(jump) > config_.max_jump_m || heading_angle_of(jump) > config_.max_jump_rad ||
                             tilt_angle_of(jump) > config_.max_jump_tilt_rad)) {
      reject("jump from the prior too large");
    } else {
      ++accepted_in_row_;
      // The scan was fused into the rolling elevation map at its prior; a jump only acquisition
      // accepts leaves every cell fused so far that far off (a 0.2 m step in z stands the same
      // ground 0.2 m above itself: an "obstacle" that never decays). Start the map over.
      if (acquiring_ && elevation_off(jump)) builder_.reset();
      T_node_last_ = r.T_target_source;
      step.T_node_sensor = r.T_target_source;
      step.T_map_sensor = map_.node_pose(node_) * r.T_target_source;
      have_pose_ = true;
      const bool was_lost = rejected_since_s_ >= 0 && t - rejected_since_s_ >= config_.lost_after_s;
      if (was_lost && accepted_in_row_ < config_.reacquire_scans) {
        // Re-acquiring after being lost: the pose is used, but the robot is not yet declared
        // localised until a few scans agree.
        step.state = RepeatState::Lost;
        step.reason = "re-acquiring";
        ++counters_.lost;
      } else {
        step.state = RepeatState::Localised;
        step.localised = true;
        rejected_since_s_ = -1;
        acquiring_ = false;
        ++counters_.localised;
      }
    }
  }
  T_node_anchor_ = step.state == RepeatState::Localised ? T_node_last_ : anchor;
  switch_nodes(step);
  step.node_index = node_;
  step.node_id = map_.node_id(node_);
  // Near the last along-track (the robot set off from the taught start): where the route passes
  // its own start again, the nearest segment overall can lie at its other end.
  // On a pruned map the route comes in stretches, one per node as that node saw it: the current
  // node's is the one this pose is measured in.
  step.track = path_.span_count() == map_.node_count()
                   ? path_.locate_in_span(step.T_map_sensor.translation().head<2>(), along_track_, node_)
                   : path_.locate_near(step.T_map_sensor.translation().head<2>(), along_track_);
  along_track_ = step.track.along_track;
  return step;
}

bool RepeatLocaliser::elevation_off(const Eigen::Isometry3d& jump) noexcept {
  return std::abs(jump.translation().z()) > kElevationResetZM || translation_of(jump) > kElevationResetM ||
         tilt_angle_of(jump) > kElevationResetTiltRad;
}

std::size_t RepeatLocaliser::next_node(std::size_t index) const noexcept {
  const std::size_t n = map_.node_count();
  if (index + 1 < n) return index + 1;
  return config_.closed_route && n > 1 ? 0 : n;
}

// Node switching: once the robot has passed the next node (its position lies beyond the next
// node along the direction the robot faced there when taught), that node is the one behind
// it. The node's own heading, not the chord from the current node: teach also makes a node
// for a turn of 5 deg (pitching onto a ramp included), a few centimetres after the last one,
// and the chord between two such nodes points anywhere (the underpass: sideways, and the
// robot never "passed" the next node again). At most one lap of switches per scan.
void RepeatLocaliser::switch_nodes(RepeatStep& step) noexcept {
  for (std::size_t hops = 0; hops < map_.node_count(); ++hops) {
    const std::size_t next = next_node(node_);
    if (next >= map_.node_count()) break;
    const Eigen::Vector3d here = step.T_map_sensor.translation();
    const Eigen::Isometry3d T_map_next = map_.node_pose(next);
    const Eigen::Vector2d forward = (T_map_next.linear() * base_from_sensor_.linear().transpose()).col(0).head<2>();
    if (forward.squaredNorm() < 1e-9 || (here - T_map_next.translation()).head<2>().dot(forward) < 0) break;
    const Eigen::Isometry3d T_map_node_old = map_.node_pose(node_);
    std::string_view error;
    const PrefetchStatus ps = prefetcher_->take(next, target_, config_.wait_for_next_node, error);
    if (ps == PrefetchStatus::Pending) {
      ++counters_.switches_deferred;
      break;
    }
    if (ps == PrefetchStatus::Failed) {
      ++counters_.load_failures;  // stays on the current node; lost once it no longer matches
      break;
    }
    if (next < node_) {  // round the closed route's seam: a new lap from the start
      ++counters_.laps;
      along_track_ = 0;
      // The map frame jumps here by teach's drift round the loop (the loop world: 0.48 m in z
      // over 86 m, until seed 002's loop closing), so the pose carried over through it is off
      // by that much: node 0 re-acquires it within the prune ellipsoid, as at the start, and
      // the rolling elevation map, fused in the last node's frame, starts over.
      acquiring_ = true;
      builder_.reset();
    }
    node_ = next;
    if (next_node(node_) < map_.node_count()) prefetcher_->request(next_node(node_));
    ++counters_.node_switches;
    step.switched_node = true;
    T_node_last_ = map_.node_pose(node_).inverse() * (T_map_node_old * T_node_last_);
    T_node_anchor_ = map_.node_pose(node_).inverse() * (T_map_node_old * T_node_anchor_);
    step.T_node_sensor = map_.node_pose(node_).inverse() * step.T_map_sensor;
  }
  step.lap = static_cast<std::uint32_t>(counters_.laps);  // after any wrap above
}

}  // namespace tnr::loc
