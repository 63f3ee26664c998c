#pragma once
// A world's route as the base drives it: the polyline offset sideways (positive left), with
// arc-length stations. Shared by the route simulation (pure pursuit along it) and the robot
// server (the start pose, the obstacle's place), so both start where a teach pass starts.
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

#include "world.hpp"

namespace tnr::sim {

struct Path {
  std::vector<Eigen::Vector2d> p;
  std::vector<double> s;
  double length() const { return s.back(); }

  // `ramp_m` > 0: the offset grows from 0 at the start to `offset` at `ramp_m` along the route
  // by a smoothstep (the route resampled every 0.25 m first): a pass that starts on the taught
  // path, heading along it, and moves out, as a robot told to drive off it does (seed 001's
  // passes; one that starts > 0.75 m off never acquires, by rule). Smooth, not linear: a linear
  // ramp starts the robot atan(offset / ramp_m) off the taught heading (11.3 deg for 1 m over
  // 5 m), past the acquisition gate's 10.3 deg, so such a pass never localised at all.
  Path(const std::vector<Waypoint>& route, double offset, double ramp_m = 0) {
    const std::vector<Waypoint> w = ramp_m > 0 ? resampled(route, 0.25) : route;
    const std::size_t n = w.size();
    double along = 0;
    for (std::size_t i = 0; i < n; ++i) {
      if (i > 0) along += std::hypot(w[i].x - w[i - 1].x, w[i].y - w[i - 1].y);
      const double here = ramp_m > 0 ? offset * smoothstep(along / ramp_m) : offset;
      // The offset direction at a vertex: the mean of the adjacent segments' left normals.
      Eigen::Vector2d dir = Eigen::Vector2d::Zero();
      if (i + 1 < n) dir += Eigen::Vector2d(w[i + 1].x - w[i].x, w[i + 1].y - w[i].y).normalized();
      if (i > 0) dir += Eigen::Vector2d(w[i].x - w[i - 1].x, w[i].y - w[i - 1].y).normalized();
      dir.normalize();
      const Eigen::Vector2d left(-dir.y(), dir.x());
      p.emplace_back(Eigen::Vector2d(w[i].x, w[i].y) + here * left);
    }
    s.push_back(0);
    for (std::size_t i = 1; i < n; ++i) s.push_back(s.back() + (p[i] - p[i - 1]).norm());
  }
  // 0 at u <= 0, 1 at u >= 1, zero slope at both ends: 3u^2 - 2u^3.
  static double smoothstep(double u) {
    u = std::clamp(u, 0.0, 1.0);
    return u * u * (3.0 - 2.0 * u);
  }
  static std::vector<Waypoint> resampled(const std::vector<Waypoint>& w, double step_m) {
    std::vector<Waypoint> out;
    for (std::size_t i = 0; i + 1 < w.size(); ++i) {
      const double len = std::hypot(w[i + 1].x - w[i].x, w[i + 1].y - w[i].y);
      const int parts = std::max(1, static_cast<int>(std::ceil(len / step_m)));
      for (int k = 0; k < parts; ++k) {
        Waypoint q = w[i];
        const double f = static_cast<double>(k) / parts;
        q.x = w[i].x + f * (w[i + 1].x - w[i].x);
        q.y = w[i].y + f * (w[i + 1].y - w[i].y);
        out.push_back(q);
      }
    }
    if (!w.empty()) out.push_back(w.back());
    return out;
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
  // The direction of travel at station `st`: towards the point 0.5 m further on (the start
  // heading of a pass), or from the point 0.5 m back at the route's end.
  double heading_at(double st) const {
    const double a = std::clamp(st, 0.0, std::max(0.0, length() - 0.5));
    const Eigen::Vector2d p0 = at(a), p1 = at(std::min(a + 0.5, length()));
    return std::atan2(p1.y() - p0.y(), p1.x() - p0.x());
  }
};

}  // namespace tnr::sim
