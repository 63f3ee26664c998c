#include "route_sim.hpp"

#include <algorithm>
#include <cmath>
#include <random>

#include "base_motion.hpp"
#include "route_path.hpp"
#include "tnr/firmware_iface/base_firmware_model.hpp"

namespace tnr::sim {
namespace {

}  // namespace

double cross_track(const std::vector<Waypoint>& route, double x, double y) noexcept {
  double best = 1e300, sign = 1;
  for (std::size_t i = 1; i < route.size(); ++i) {
    const double ax = route[i - 1].x, ay = route[i - 1].y, dx = route[i].x - ax, dy = route[i].y - ay;
    const double len2 = dx * dx + dy * dy;
    const double u = len2 > 0 ? std::clamp(((x - ax) * dx + (y - ay) * dy) / len2, 0.0, 1.0) : 0.0;
    const double d = std::hypot(ax + u * dx - x, ay + u * dy - y);
    if (d < best) {
      best = d;
      sign = dx * (y - ay) - dy * (x - ax) >= 0 ? 1 : -1;
    }
  }
  return route.size() < 2 ? 0.0 : sign * best;
}

Eigen::Isometry3d pose_from_xyzrpy(const std::array<double, 6>& v) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(v[0], v[1], v[2]);
  T.linear() = (Eigen::AngleAxisd(v[5], Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(v[4], Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(v[3], Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  return T;
}

Trajectory::Trajectory(std::vector<TruthSample> samples, const Eigen::Isometry3d& base_from_lidar)
    : samples_(std::move(samples)), base_from_lidar_(base_from_lidar) {}

Eigen::Isometry3d pose_of(const TruthSample& s) { return pose_from_xyzrpy({s.x, s.y, s.z, s.roll, s.pitch, s.yaw}); }

Eigen::Isometry3d interpolate_pose(const TruthSample& a, const TruthSample& b, double t) {
  const double f = std::clamp((t - a.t) / (b.t - a.t), 0.0, 1.0);
  const auto lerp = [f](double x, double y) { return x + f * (y - x); };
  return pose_from_xyzrpy({lerp(a.x, b.x), lerp(a.y, b.y), lerp(a.z, b.z), lerp(a.roll, b.roll),
                           lerp(a.pitch, b.pitch), a.yaw + f * wrap_angle(b.yaw - a.yaw)});
}

Eigen::Isometry3d Trajectory::base_pose(double t) const noexcept {
  const auto& v = samples_;
  if (t <= v.front().t) return pose_of(v.front());
  if (t >= v.back().t) return pose_of(v.back());
  // Uniform sampling: index directly.
  const double dt = (v.back().t - v.front().t) / static_cast<double>(v.size() - 1);
  const auto i = std::min(static_cast<std::size_t>((t - v.front().t) / dt), v.size() - 2);
  return interpolate_pose(v[i], v[i + 1], t);
}

Eigen::Isometry3d Trajectory::lidar_pose(double t) const noexcept { return base_pose(t) * base_from_lidar_; }

RouteSimResult simulate_route(const World& world, const RouteSimConfig& c, const drivers::BaseDriverConfig& base,
                              const std::function<void(const fw::can::Frame&, double)>& log_frame) {
  RouteSimResult result;
  const Path path(world.route(), c.offset_m, c.offset_ramp_m);
  result.route_length_m = path.length();
  std::mt19937_64 rng(c.seed * 0x9E3779B97F4A7C15ull + 7);
  std::normal_distribution<double> gauss(0.0, 1.0);

  fw::BaseModelConfig model_config;
  model_config.protocol = base.protocol;
  model_config.gear_ratio = base.gear_ratio;
  fw::BaseFirmwareModel model(model_config);
  drivers::BaseDriver driver(base);
  std::array<fw::can::Frame, drivers::BaseDriver::kMaxFramesPerTick> out{};

  // Start on the route's first point (offset), facing along it.
  const Eigen::Vector2d p0 = path.at(0);
  PlanarPose pose{p0.x(), p0.y(), path.heading_at(0)};
  double station = 0;

  const double dt = 1.0 / c.physics_hz;
  const int control_every = std::max(1, static_cast<int>(std::lround(c.physics_hz / base.demand_hz)));
  const int truth_every = std::max(1, static_cast<int>(std::lround(c.physics_hz / c.ground_truth_hz)));
  const double settle_s = 0.2;  // standstill while the controllers start reporting
  const double limit_s = c.seconds > 0 ? c.seconds : 2.0 * path.length() / c.cruise_speed_m_s + 30.0;
  const WheelBase wheels{base.geometry.wheel_radius_m, base.geometry.effective_track(), c.wheel_slip};
  std::vector<TruthSample> fine;
  bool running = false, finishing = false;
  double finish_at = 0;

  for (long k = 0;; ++k) {
    const double t_rel = k * dt;
    const double t = c.start_time_s + t_rel;
    if (t_rel > limit_s) break;
    // Bus: the controllers' frames reach the driver (and the log).
    model.advance(t);
    fw::can::Frame f;
    while (model.pop(f)) {
      driver.on_frame(f, t);
      log_frame(f, t);
      ++result.frames;
    }
    if (k % control_every == 0) {
      if (!running && t_rel >= settle_s) running = driver.resume(t) == drivers::ResumeStatus::Running;
      if (running && !finishing) {
        // Pure pursuit on the (offset) path.
        const double x = pose.x, y = pose.y, yaw = pose.yaw;
        station = path.project({x, y}, station);
        const Eigen::Vector2d goal = path.at(station + c.lookahead_m);
        const double dx = goal.x() - x, dy = goal.y() - y;
        const double lx = std::cos(yaw) * dx + std::sin(yaw) * dy, ly = -std::sin(yaw) * dx + std::cos(yaw) * dy;
        const double l2 = std::max(lx * lx + ly * ly, 1e-6);
        const double remaining = path.length() - station;
        double v = std::min(c.cruise_speed_m_s, std::max(0.15, remaining));  // slow down at the end
        if (lx < 0) v = 0.2;  // goal behind: turn towards it slowly
        double w = v * 2.0 * ly / l2;
        v *= 1.0 + c.speed_noise_sd * gauss(rng);
        w += c.heading_noise_sd_rad_s * gauss(rng);
        v = std::clamp(v, -base.limits.max_v_m_s, base.limits.max_v_m_s);
        w = std::clamp(w, -base.limits.max_w_rad_s, base.limits.max_w_rad_s);
        driver.command(v, w, t);
        if (remaining < 0.05 || (c.seconds == 0 && station >= path.length() - 0.05)) {
          finishing = true;
          result.reached_end = true;
          finish_at = t_rel;
        }
      } else if (finishing) {
        driver.command(0.0, 0.0, t);
        if (c.seconds == 0 && t_rel - finish_at > 1.0) break;  // stood still for a second
      }
      const std::size_t n = driver.tick(t, out);
      for (std::size_t i = 0; i < n; ++i) {
        model.receive(out[i], t);
        log_frame(out[i], t);
        ++result.frames;
      }
    }
    // Physics: the wheels' true speeds move the base along an exact arc over dt.
    if (k % truth_every == 0) result.truth.push_back(place_on_ground(world, t, pose));
    fine.push_back(place_on_ground(world, t, pose));
    const double ds = drive_arc(pose, model, wheels, fine.back().pitch, dt);
    result.distance_m += std::abs(ds);
  }
  result.trajectory = std::make_unique<Trajectory>(std::move(fine), pose_from_xyzrpy(c.lidar_extrinsic));
  return result;
}

}  // namespace tnr::sim
