// Ground height, gradient and ray casting.
#include "world_ground.hpp"

#include <algorithm>
#include <cmath>

namespace tnr::sim {

double Ground::height(double x, double y) const noexcept {
  switch (type) {
    case Type::flat: return base;
    case Type::ramp: {
      const double s = (x - origin_x) * cos_h + (y - origin_y) * sin_h - start;
      return base + slope * std::clamp(s, 0.0, length);
    }
    case Type::hills: {
      double h = base;
      for (const Wave& w : waves) h += w.a * std::sin(w.kx * x + w.ky * y + w.phase);
      return h;
    }
  }
  return base;
}

Eigen::Vector2d Ground::gradient(double x, double y) const noexcept {
  switch (type) {
    case Type::flat: return Eigen::Vector2d::Zero();
    case Type::ramp: {
      const double s = (x - origin_x) * cos_h + (y - origin_y) * sin_h - start;
      if (s < 0 || s > length) return Eigen::Vector2d::Zero();
      return {slope * cos_h, slope * sin_h};
    }
    case Type::hills: {
      Eigen::Vector2d g = Eigen::Vector2d::Zero();
      for (const Wave& w : waves) g += w.a * std::cos(w.kx * x + w.ky * y + w.phase) * Eigen::Vector2d(w.kx, w.ky);
      return g;
    }
  }
  return Eigen::Vector2d::Zero();
}

double Ground::lipschitz() const noexcept {
  switch (type) {
    case Type::flat: return 0.0;
    case Type::ramp: return std::abs(slope);
    case Type::hills: {
      double l = 0;
      for (const Wave& w : waves) l += std::abs(w.a) * std::hypot(w.kx, w.ky);
      return l;
    }
  }
  return 0.0;
}

double Ground::min_height() const noexcept {
  if (type == Type::ramp) return std::min(base, base + slope * length);
  if (type == Type::hills) {
    double a = 0;
    for (const Wave& w : waves) a += std::abs(w.a);
    return base - a;
  }
  return base;
}

double Ground::max_height() const noexcept {
  if (type == Type::ramp) return std::max(base, base + slope * length);
  if (type == Type::hills) return 2 * base - min_height();
  return base;
}

bool Ground::cast(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_min, double t_max, double& t,
                  Eigen::Vector3d& normal) const noexcept {
  if (type == Type::flat) {
    if (std::abs(d.z()) < 1e-15) return false;
    const double th = (base - o.z()) / d.z();
    if (th < t_min || th >= t_max) return false;
    t = th;
    normal = {0.0, 0.0, d.z() < 0 ? 1.0 : -1.0};
    return true;
  }
  // Only the part of the ray inside the height band [min, max] can cross the surface.
  const double lo = min_height(), hi = max_height();
  double a = t_min, b = t_max;
  if (std::abs(d.z()) < 1e-15) {
    if (o.z() > hi) return false;  // level and above every hill
  } else {
    const double t_lo = (lo - o.z()) / d.z(), t_hi = (hi - o.z()) / d.z();
    a = std::max(a, std::min(t_lo, t_hi));
    b = std::min(b, std::max(t_lo, t_hi));
  }
  if (a >= b) return false;
  const auto gap = [&](double s) {
    const Eigen::Vector3d p = o + s * d;
    return p.z() - height(p.x(), p.y());
  };
  // The gap (ray height above ground) falls at most this fast per metre of ray.
  const double fall = lipschitz() * std::hypot(d.x(), d.y()) - d.z();
  double s = a, g = gap(s);
  if (g <= 0) return false;  // starting under the ground: nothing sensible to see
  if (fall <= 0) return false;
  constexpr double kMinStep = 0.02, kTol = 1e-3;
  while (s < b) {
    const double step = std::max(g / fall, kMinStep);
    const double s2 = std::min(s + step, b);
    const double g2 = gap(s2);
    if (g2 <= 0) {
      double l = s, r = s2;  // gap(l) > 0 >= gap(r)
      while (r - l > kTol) {
        const double m = 0.5 * (l + r);
        (gap(m) > 0 ? l : r) = m;
      }
      // A last secant step: exact on planar pieces (the ramp), within tolerance elsewhere.
      const double gl = gap(l), gr = gap(r);
      const double root = gl - gr > 0 ? l + (r - l) * gl / (gl - gr) : r;
      if (root < t_min || root >= t_max) return false;
      const Eigen::Vector3d p = o + root * d;
      const Eigen::Vector2d grad = gradient(p.x(), p.y());
      t = root;
      normal = Eigen::Vector3d(-grad.x(), -grad.y(), 1.0).normalized();
      return true;
    }
    if (s2 >= b) break;
    s = s2, g = g2;
  }
  return false;
}

}  // namespace tnr::sim
