#pragma once
// The Husky driving a world's route, closed loop through the real base driver and the base
// firmware model: a pure-pursuit tracker sends (v, w) to drivers::BaseDriver at 50 Hz, its
// demand frames reach fw::BaseFirmwareModel, whose wheels (first-order dynamics) move the
// robot; their feedback goes back to the driver. Every frame on the bus is logged, so the
// base log is consistent with the motion by construction. The true pose integrates the
// model's wheel speeds (less the configured slip) as an exact arc at 1 kHz, and sits on the
// world's terrain (z, roll, pitch from the height field).
#include <Eigen/Geometry>
#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

#include "geometry.hpp"
#include "tnr/drivers/base_driver.hpp"
#include "tnr/firmware_iface/can_frame.hpp"
#include "world.hpp"

namespace tnr::sim {

struct RouteSimConfig {
  double start_time_s = 1767225600.0;  // 2026-01-01 00:00:00 UTC on the record clock
  double seconds = 0;                  // 0: until the route's end
  double cruise_speed_m_s = 0.8;
  double lookahead_m = 1.0;
  double offset_m = 0;                 // lateral offset from the route, positive left (repeat passes)
  double offset_ramp_m = 0;            // > 0: the offset reached this far along, from 0 at the start
  double speed_noise_sd = 0;           // relative, per control period (repeat passes)
  double heading_noise_sd_rad_s = 0;   // added to the commanded turn rate
  double wheel_slip = 0;               // fraction of wheel travel that does not move the base
  double physics_hz = 1000, ground_truth_hz = 100;
  // The lidar in the base frame: x, y, z, roll, pitch, yaw (m, rad). On top of the Husky.
  std::array<double, 6> lidar_extrinsic = {0.05, 0.0, 0.62, 0.0, 0.0, 0.0};
  std::uint64_t seed = 1;
};

struct TruthSample {
  double t = 0, x = 0, y = 0, z = 0, roll = 0, pitch = 0, yaw = 0;
};

// The base's true trajectory, sampled at physics_hz; lidar poses interpolate it.
class Trajectory final : public SensorTrajectory {
 public:
  Trajectory(std::vector<TruthSample> samples, const Eigen::Isometry3d& base_from_lidar);
  Eigen::Isometry3d base_pose(double t_s) const noexcept;
  Eigen::Isometry3d lidar_pose(double t_s) const noexcept override;
  double start_s() const noexcept override { return samples_.front().t; }
  double end_s() const noexcept override { return samples_.back().t; }
  const std::vector<TruthSample>& samples() const noexcept { return samples_; }

 private:
  std::vector<TruthSample> samples_;
  Eigen::Isometry3d base_from_lidar_;
};

Eigen::Isometry3d pose_from_xyzrpy(const std::array<double, 6>& p);
// A sample's pose, and the pose between two samples at t_s (linear, the yaw the short way
// round): how every trajectory of samples interpolates (Trajectory, TruthRing).
Eigen::Isometry3d pose_of(const TruthSample& s);
Eigen::Isometry3d interpolate_pose(const TruthSample& a, const TruthSample& b, double t_s);

struct RouteSimResult {
  std::vector<TruthSample> truth;  // at ground_truth_hz
  std::unique_ptr<Trajectory> trajectory;
  double route_length_m = 0;
  double distance_m = 0;  // driven
  bool reached_end = false;
  std::uint64_t frames = 0;
};

// Signed distance (left of the direction of travel positive) from (x, y) to the route polyline:
// the cross-track error of seed 001.
double cross_track(const std::vector<Waypoint>& route, double x, double y) noexcept;

// Drives the route; every bus frame (both directions) goes to `log_frame` with its time.
RouteSimResult simulate_route(const World& world, const RouteSimConfig& config,
                              const drivers::BaseDriverConfig& base,
                              const std::function<void(const fw::can::Frame&, double)>& log_frame);

}  // namespace tnr::sim
