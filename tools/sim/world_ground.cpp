// Ground height, gradient and ray casting.
#include "world_ground.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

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
  if (type == Type::ramp) return cast_ramp(o, d, t_min, t_max, t, normal);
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
  // The gap and its rate of descent along the ray, with one sincos per wave.
  const auto gap_rate = [&](double s, double& rate) {
    const Eigen::Vector3d p = o + s * d;
    double h = base, gx = 0, gy = 0;
    for (const Wave& w : waves) {
      const double arg = w.kx * p.x() + w.ky * p.y() + w.phase;
      const double sn = std::sin(arg), cs = std::cos(arg);
      h += w.a * sn, gx += w.a * cs * w.kx, gy += w.a * cs * w.ky;
    }
    rate = gx * d.x() + gy * d.y() - d.z();
    return p.z() - h;
  };
  // The gap (ray height above ground) falls at most this fast per metre of ray...
  const double sh = std::hypot(d.x(), d.y());
  const double fall = lipschitz() * sh - d.z();
  // ...and its rate changes at most this fast (the hills' curvature bound along the ray).
  double curvature = 0;
  for (const Wave& w : waves) curvature += std::abs(w.a) * (w.kx * w.kx + w.ky * w.ky);
  curvature *= sh * sh;
  double s = a, rate = 0, g = gap_rate(s, rate);
  if (g <= 0) return false;  // starting under the ground: nothing sensible to see
  if (fall <= 0) return false;
  // Steps never below kMinStep: near grazing the safe step shrinks geometrically, and a
  // crossing shallower than that over 0.2 m is a few millimetres deep on these smooth grounds.
  constexpr double kMinStep = 0.2;
  while (s < b) {
    // The larger of two safe steps: the slope bound alone, and the local descent rate plus
    // the curvature bound (a Newton-like step that lands next to the crossing).
    const Eigen::Vector3d p = o + s * d;
    double safe = g / fall;
    if (curvature > 0) safe = std::max(safe, (-rate + std::sqrt(rate * rate + 2 * curvature * g)) / curvature);
    if (g < 1e-5) {  // converged from above to 10 um (the sensor's noise is 2 cm)
      if (s < t_min || s >= t_max) return false;
      const Eigen::Vector2d grad = gradient(p.x(), p.y());
      t = s;
      normal = Eigen::Vector3d(-grad.x(), -grad.y(), 1.0).normalized();
      return true;
    }
    const double step = std::max(safe, kMinStep);
    const double s2 = std::min(s + step, b);
    double rate2 = 0;
    const double g2 = gap_rate(s2, rate2);
    if (g2 <= 0) {
      // Bracketed: gap(l) > 0 >= gap(r). Regula falsi with the Illinois fix converges
      // superlinearly (exactly in one step on a plane: the ramp).
      double l = s, r = s2, gl = g, gr = g2;
      int side = 0;
      for (int i = 0; i < 40 && r - l > 1e-6; ++i) {
        const double m = l + (r - l) * gl / (gl - gr);
        const double gm = gap(m);
        if (std::abs(gm) < 1e-5) {
          l = r = m;
          break;
        }
        if (gm > 0) {
          l = m, gl = gm;
          if (side == 1) gr *= 0.5;
          side = 1;
        } else {
          r = m, gr = gm;
          if (side == -1) gl *= 0.5;
          side = -1;
        }
      }
      const double root = r;
      if (root < t_min || root >= t_max) return false;
      const Eigen::Vector3d q = o + root * d;
      const Eigen::Vector2d grad = gradient(q.x(), q.y());
      t = root;
      normal = Eigen::Vector3d(-grad.x(), -grad.y(), 1.0).normalized();
      return true;
    }
    if (s2 >= b) break;
    s = s2, g = g2, rate = rate2;
  }
  return false;
}

bool Ground::cast_ramp(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_min, double t_max, double& t,
                       Eigen::Vector3d& normal) const noexcept {
  // Three planes: level before the ramp (s < 0), the slope (0 <= s <= length), level after.
  // Along the ray, s is linear: s(t) = s0 + t ds.
  const double s0 = (o.x() - origin_x) * cos_h + (o.y() - origin_y) * sin_h - start;
  const double ds = d.x() * cos_h + d.y() * sin_h;
  double best = t_max;
  bool found = false;
  const auto consider = [&](double th, double s_lo, double s_hi, const Eigen::Vector3d& n) {
    if (!(th >= t_min && th < best)) return;
    const double sv = s0 + th * ds;
    if (sv < s_lo || sv > s_hi) return;
    best = th, normal = n.dot(d) > 0 ? Eigen::Vector3d(-n) : n, found = true;
  };
  constexpr double inf = std::numeric_limits<double>::infinity();
  if (std::abs(d.z()) > 1e-15) {
    consider((base - o.z()) / d.z(), -inf, 0.0, Eigen::Vector3d::UnitZ());
    consider((base + slope * length - o.z()) / d.z(), length, inf, Eigen::Vector3d::UnitZ());
  }
  // z = base + slope * s  <=>  o.z + t dz = base + slope (s0 + t ds)
  const double denom = d.z() - slope * ds;
  if (std::abs(denom) > 1e-15)
    consider((base + slope * s0 - o.z()) / denom, 0.0, length,
             Eigen::Vector3d(-slope * cos_h, -slope * sin_h, 1.0).normalized());
  if (found) t = best;
  return found;
}

}  // namespace tnr::sim
