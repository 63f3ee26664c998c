#include "route_sim.hpp"

#include <algorithm>
#include <cmath>
#include <random>

#include "tnr/firmware_iface/base_firmware_model.hpp"

namespace tnr::sim {
namespace {

// The route as a polyline, offset sideways (positive left), with arc-length stations.
struct Path {
  std::vector<Eigen::Vector2d> p;
  std::vector<double> s;
  double length() const { return s.back(); }

  Path(const std::vector<Waypoint>& w, double offset) {
    const std::size_t n = w.size();
    for (std::size_t i = 0; i < n; ++i) {
      // The offset direction at a vertex: the mean of the adjacent segments' left normals.
      Eigen::Vector2d dir = Eigen::Vector2d::Zero();
      if (i + 1 < n) dir += Eigen::Vector2d(w[i + 1].x - w[i].x, w[i + 1].y - w[i].y).normalized();
      if (i > 0) dir += Eigen::Vector2d(w[i].x - w[i - 1].x, w[i].y - w[i - 1].y).normalized();
      dir.normalize();
      const Eigen::Vector2d left(-dir.y(), dir.x());
      p.emplace_back(Eigen::Vector2d(w[i].x, w[i].y) + offset * left);
    }
    s.push_back(0);
    for (std::size_t i = 1; i < n; ++i) s.push_back(s.back() + (p[i] - p[i - 1]).norm());
  }
  // The point at station `st` (clamped).
  Eigen::Vector2d at(double st) const {
    st = std::clamp(st, 0.0, length());
    const auto it = std::upper_bound(s.begin(), s.end(), st);
    const std::size_t i = std::min<std::size_t>(static_cast<std::size_t>(it - s.begin()), p.size() - 1);
    const std::size_t a = i == 0 ? 0 : i - 1;
    const double seg = s[i] - s[a];
    const double f = seg > 0 ? (st - s[a]) / seg : 0;
    return p[a] + f * (p[i] - p[a]);
  }
  // The station of the closest point, searched forward from `hint` (the robot only advances).
  double project(const Eigen::Vector2d& q, double hint) const {
    double best = hint, best_d = 1e300;
    for (std::size_t i = 1; i < p.size(); ++i) {
      if (s[i] < hint - 2.0) continue;
      if (s[i - 1] > hint + 5.0) break;
      const Eigen::Vector2d d = p[i] - p[i - 1];
      const double len2 = d.squaredNorm();
      const double f = len2 > 0 ? std::clamp((q - p[i - 1]).dot(d) / len2, 0.0, 1.0) : 0.0;
      const double dist = (p[i - 1] + f * d - q).norm();
      if (dist < best_d) {
        best_d = dist;
        best = s[i - 1] + f * std::sqrt(len2);
      }
    }
    return std::max(best, hint);
  }
};

double wrap(double a) { return std::remainder(a, 2.0 * M_PI); }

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

Eigen::Isometry3d Trajectory::base_pose(double t) const noexcept {
  const auto& v = samples_;
  if (t <= v.front().t) return pose_from_xyzrpy({v.front().x, v.front().y, v.front().z, v.front().roll, v.front().pitch, v.front().yaw});
  if (t >= v.back().t) return pose_from_xyzrpy({v.back().x, v.back().y, v.back().z, v.back().roll, v.back().pitch, v.back().yaw});
  // Uniform sampling: index directly.
  const double dt = (v.back().t - v.front().t) / static_cast<double>(v.size() - 1);
  const auto i = std::min(static_cast<std::size_t>((t - v.front().t) / dt), v.size() - 2);
  const TruthSample& a = v[i];
  const TruthSample& b = v[i + 1];
  const double f = std::clamp((t - a.t) / (b.t - a.t), 0.0, 1.0);
  const auto lerp = [f](double x, double y) { return x + f * (y - x); };
  return pose_from_xyzrpy({lerp(a.x, b.x), lerp(a.y, b.y), lerp(a.z, b.z), lerp(a.roll, b.roll),
                           lerp(a.pitch, b.pitch), a.yaw + f * wrap(b.yaw - a.yaw)});
}

Eigen::Isometry3d Trajectory::lidar_pose(double t) const noexcept { return base_pose(t) * base_from_lidar_; }

RouteSimResult simulate_route(const World& world, const RouteSimConfig& c, const drivers::BaseDriverConfig& base,
                              const std::function<void(const fw::can::Frame&, double)>& log_frame) {
  RouteSimResult result;
  const Path path(world.route(), c.offset_m);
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
  const Eigen::Vector2d p0 = path.at(0), p1 = path.at(std::min(0.5, path.length()));
  double x = p0.x(), y = p0.y(), yaw = std::atan2(p1.y() - p0.y(), p1.x() - p0.x());
  double station = 0;

  const double dt = 1.0 / c.physics_hz;
  const int control_every = std::max(1, static_cast<int>(std::lround(c.physics_hz / base.demand_hz)));
  const int truth_every = std::max(1, static_cast<int>(std::lround(c.physics_hz / c.ground_truth_hz)));
  const double settle_s = 0.2;  // standstill while the controllers start reporting
  const double limit_s = c.seconds > 0 ? c.seconds : 2.0 * path.length() / c.cruise_speed_m_s + 30.0;
  const double r = base.geometry.wheel_radius_m, track = base.geometry.effective_track();
  std::vector<TruthSample> fine;
  bool running = false, finishing = false;
  double finish_at = 0;

  const auto place = [&](double t) {
    TruthSample s;
    s.t = t;
    s.x = x;
    s.y = y;
    s.z = world.ground_height(x, y);
    const Eigen::Vector2d g = world.ground_gradient(x, y);
    // Slope along and across the heading: pitch up when climbing (nose up = negative pitch
    // about +y in a z-up, x-forward frame), roll right-side-down when the ground falls to the right.
    const double along = g.x() * std::cos(yaw) + g.y() * std::sin(yaw);
    const double across = -g.x() * std::sin(yaw) + g.y() * std::cos(yaw);
    s.pitch = -std::atan(along);
    s.roll = std::atan(across);
    s.yaw = yaw;
    return s;
  };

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
    const double left = 0.5 * (model.wheel_speed(0) + model.wheel_speed(1)) * r * (1.0 - c.wheel_slip);
    const double right = 0.5 * (model.wheel_speed(2) + model.wheel_speed(3)) * r * (1.0 - c.wheel_slip);
    if (k % truth_every == 0) result.truth.push_back(place(t));
    fine.push_back(place(t));
    const double ds = 0.5 * (left + right) * dt, dth = (right - left) / track * dt;
    const double h = 0.5 * dth;
    const double chord = std::abs(h) < 1e-9 ? ds : ds * std::sin(h) / h;
    // On a slope the wheels roll along the ground: the horizontal advance is cos(pitch) of it.
    const double horizontal = std::cos(fine.back().pitch);
    x += chord * std::cos(yaw + h) * horizontal;
    y += chord * std::sin(yaw + h) * horizontal;
    yaw = wrap(yaw + dth);
    result.distance_m += std::abs(ds);
  }
  result.trajectory = std::make_unique<Trajectory>(std::move(fine), pose_from_xyzrpy(c.lidar_extrinsic));
  return result;
}

}  // namespace tnr::sim
