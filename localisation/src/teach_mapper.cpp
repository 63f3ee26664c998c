#include "tnr/localisation/teach_mapper.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "tnr/localisation/deskew.hpp"

namespace tnr::loc {

std::string_view to_string(TeachEvent e) noexcept {
  switch (e) {
    case TeachEvent::FirstNode: return "first_node";
    case TeachEvent::Tracked: return "tracked";
    case TeachEvent::NewNode: return "new_node";
    case TeachEvent::OdometryOnly: return "odometry_only";
    case TeachEvent::NoOdometry: return "no_odometry";
    case TeachEvent::EmptyScan: return "empty_scan";
  }
  return "?";
}

double translation_of(const Eigen::Isometry3d& T) noexcept { return T.translation().norm(); }
double rotation_angle_of(const Eigen::Isometry3d& T) noexcept {
  return Eigen::AngleAxisd(T.linear()).angle();
}
double heading_angle_of(const Eigen::Isometry3d& T) noexcept {
  const Eigen::Quaterniond q(T.linear());
  // The twist about z of q = twist * swing: its angle is 2 atan2(q_z, q_w).
  const double a = std::abs(2.0 * std::atan2(q.z(), q.w()));
  return a > std::numbers::pi ? 2.0 * std::numbers::pi - a : a;
}
double tilt_angle_of(const Eigen::Isometry3d& T) noexcept {
  return std::acos(std::clamp(T.linear()(2, 2), -1.0, 1.0));
}

Eigen::Isometry3d odometry_delta(const OdometryTrack& odometry, const Eigen::Isometry3d& base_from_sensor, double t0,
                                 double t1) noexcept {
  const auto a = odometry.pose(t0);
  const auto b = odometry.pose(t1);
  if (!a || !b) return Eigen::Isometry3d::Identity();
  return (*a * base_from_sensor).inverse() * (*b * base_from_sensor);
}

TeachMapper::TeachMapper(const TeachConfig& config, const IcpConfig& icp, const LocalMapConfig& local_map,
                         const mapping::ElevationMapConfig& elevation, const Eigen::Isometry3d& base_from_sensor,
                         std::size_t scan_capacity)
    : config_(config),
      base_from_sensor_(base_from_sensor),
      builder_(local_map, elevation, scan_capacity),
      target_(icp),
      next_target_(icp, local_map.max_points),
      icp_(icp),
      deskewed_(scan_capacity),
      node_cloud_(local_map.max_points),
      seed_(icp.seed) {}

GravityTiltInput TeachMapper::gravity_input(const fw::Scan& scan, const Eigen::Isometry3d& increment, double dt,
                                            double speed_m_s) const noexcept {
  GravityTiltInput in;
  in.specific_force_m_s2 = scan.info().specific_force_m_s2;
  in.imu_packets = scan.info().imu_packets;
  if (dt > 1e-3) {
    in.turn_rate_rad_s = rotation_angle_of(increment) / dt;
    in.speed_change_m_s2 = (speed_m_s - last_speed_m_s_) / dt;
  }
  return in;
}

TeachStep TeachMapper::on_scan(const fw::Scan& scan, const OdometryTrack& odometry) noexcept {
  TeachStep step;
  ++counters_.scans;
  const double t = scan.info().end_time_s;
  step.time_s = t;
  if (odometry.empty()) {
    step.event = TeachEvent::NoOdometry;
    ++counters_.skipped;
    return step;
  }
  const DeskewStats ds = deskew_scan(scan, odometry, base_from_sensor_, t, deskewed_);
  if (ds.points < 100) {
    step.event = TeachEvent::EmptyScan;
    ++counters_.skipped;
    return step;
  }

  // The prior: the last pose moved by the odometry since.
  const Eigen::Isometry3d increment = odometry_delta(odometry, base_from_sensor_, last_time_s_, t);
  // The base's motion over the scan, for the gravity hold's gate (none before the first scan).
  const double dt = last_time_s_ > 0 ? t - last_time_s_ : 0.0;
  const double speed_m_s = dt > 1e-3 ? translation_of(increment) / dt : 0.0;
  const GravityTiltInput gravity = gravity_input(scan, increment, dt, speed_m_s);
  const Eigen::Isometry3d prior = have_node_ ? Eigen::Isometry3d(T_node_last_ * increment) : Eigen::Isometry3d::Identity();
  const Eigen::Isometry3d T_map_prior = have_node_ ? Eigen::Isometry3d(node_.T_map_sensor * prior)
                                                   : Eigen::Isometry3d(*odometry.pose(t) * base_from_sensor_);
  const mapping::FeatureCloud& cloud = builder_.build({deskewed_.data(), ds.points}, T_map_prior);

  if (!have_node_) {
    // Node 0 sits where the odometry puts the sensor at the first scan (the map frame is the
    // odometry frame at start-up, gravity-aligned).
    step.event = TeachEvent::FirstNode;
    step.new_node = true;
    // On a slope the start is not level: the accelerometers say by how much (gain 1, at rest).
    GravityTiltConfig at_rest = config_.gravity;
    at_rest.gain = at_rest.gain > 0 ? 1.0 : 0.0;
    bool tilted = false;
    step.T_map_sensor = T_map_prior;
    step.T_map_sensor.linear() *= gravity_correction(T_map_prior.linear(), gravity, at_rest, &tilted);
    counters_.gravity_corrections += tilted ? 1 : 0;
    step.T_node_sensor = Eigen::Isometry3d::Identity();
  } else {
    Eigen::Isometry3d T_node_scan = prior;
    bool accepted = false;
    if (config_.icp_odometry) {
      if (next_target_.pending()) {  // the current node's target, built since its scan
        // A node too sparse for a target leaves it not ready: align() then says too_few_points
        // and the scan falls back to the odometry, as it did when the build ran here.
        bool waited = false;
        next_target_.take(target_, waited);
        counters_.target_waits += waited ? 1 : 0;
      }
      step.icp = icp_.align(target_, cloud, prior, seed_++);
      const Eigen::Isometry3d jump = prior.inverse() * step.icp.T_target_source;
      accepted = (step.icp.status == IcpStatus::Converged || step.icp.status == IcpStatus::MaxIterations) &&
                 step.icp.inlier_ratio >= config_.min_inlier_ratio && translation_of(jump) <= config_.max_prior_jump_m &&
                 rotation_angle_of(jump) <= config_.max_prior_jump_rad;
      if (accepted)
        T_node_scan = config_.fuse_prior ? fuse_with_prior(step.icp, prior, increment, config_.prior) : step.icp.T_target_source;
    }
    step.event = accepted ? TeachEvent::Tracked : TeachEvent::OdometryOnly;
    accepted ? ++counters_.icp_accepted : ++counters_.odometry_only;
    bool tilted = false;
    const Eigen::Matrix3d R_map_scan = node_.T_map_sensor.linear() * T_node_scan.linear();
    T_node_scan.linear() *= gravity_correction(R_map_scan, gravity, config_.gravity, &tilted);
    counters_.gravity_corrections += tilted ? 1 : 0;
    step.T_node_sensor = T_node_scan;
    step.T_map_sensor = node_.T_map_sensor * T_node_scan;
    if (translation_of(T_node_scan) >= config_.node_spacing_m || rotation_angle_of(T_node_scan) >= config_.node_angle_rad) {
      step.new_node = true;
      if (step.event == TeachEvent::Tracked) step.event = TeachEvent::NewNode;
    }
  }

  last_speed_m_s_ = speed_m_s;
  last_time_s_ = t;
  if (!step.new_node) {
    T_node_last_ = step.T_node_sensor;
    return step;
  }
  // The scan becomes the node: its edge from the previous node, its local map, a fresh target.
  TeachNode next;
  next.id = have_node_ ? node_.id + 1 : 0;
  next.time_s = t;
  next.T_map_sensor = step.T_map_sensor;
  next.T_prev_this = step.T_node_sensor;
  if (have_node_) {
    counters_.distance_m += translation_of(step.T_node_sensor);
    // Without a usable ICP covariance (odometry-only steps), a conservative diagonal: 5 % of
    // the step in translation, 1 deg in rotation, so later consumers never divide by zero.
    const bool icp_cov = step.event == TeachEvent::NewNode && step.icp.covariance.allFinite();
    if (icp_cov) {
      next.covariance = step.icp.covariance;
    } else {
      const double s = std::max(0.05 * translation_of(step.T_node_sensor), 0.01);
      next.covariance.setZero();
      next.covariance.diagonal() << s * s, s * s, s * s, 3e-4, 3e-4, 3e-4;
    }
  }
  node_cloud_.clear();
  for (std::size_t i = 0; i < cloud.size(); ++i) node_cloud_.push(cloud.points()[i], cloud.classes()[i], cloud.variances()[i]);
  next.local_map = &node_cloud_;
  node_ = next;
  have_node_ = true;
  if (config_.icp_odometry) next_target_.submit(node_cloud_, node_.id + 1);
  T_node_last_ = Eigen::Isometry3d::Identity();
  ++counters_.nodes;
  return step;
}

}  // namespace tnr::loc
