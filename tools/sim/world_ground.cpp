// Ground height, gradient and ray casting.
#include "world_ground.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace tnr::sim {
namespace {

// sin and cos of x (|x| < 1e5) to about 2e-16 absolute: x = q pi/32 + r (Cody-Waite, |r| <=
// pi/64), sin/cos of q pi/32 from a 64-entry table, of r from short Taylor polynomials, and the
// angle-sum formulas. Inline and short, so the march's few waves cost a few dozen flops each
// instead of a libm call; it agrees with std::sin / std::cos (which height() and gradient()
// use) far below the march's 10 um convergence. The table is built once, deterministically.
struct SinTable {
  double s[64], c[64];
  SinTable() noexcept {
    for (int i = 0; i < 64; ++i) {
      const double a = i * (3.14159265358979323846 / 32);
      s[i] = std::sin(a), c[i] = std::cos(a);
    }
  }
};
const SinTable kSinTable;

inline void fast_sincos(double x, double& sn, double& cs) noexcept {
  constexpr double kInvStep = 10.185916357881301489;        // 32 / pi
  constexpr double kStepHi = 9.817477042088285e-02;   // pi/32 to 34 bits: q * kStepHi is exact
  constexpr double kStepLo = 3.79818781656637e-12;   // pi/32 - kStepHi
  constexpr double kRound = 6755399441055744.0;  // 1.5 * 2^52: adding it rounds to an integer
  const double q = (x * kInvStep + kRound) - kRound;
  const double r = (x - q * kStepHi) - q * kStepLo;
  const double r2 = r * r;
  const double sr = r + r * r2 * (-1.0 / 6 + r2 * (1.0 / 120 + r2 * (-1.0 / 5040 + r2 * (1.0 / 362880))));
  const double cr = 1 + r2 * (-0.5 + r2 * (1.0 / 24 + r2 * (-1.0 / 720 + r2 * (1.0 / 40320))));
  const std::size_t k = static_cast<std::size_t>(static_cast<long long>(q) & 63);
  const double S = kSinTable.s[k], C = kSinTable.c[k];
  sn = S * cr + C * sr;
  cs = C * cr - S * sr;
}

}  // namespace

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
  if (prepared_) return cast_hills(march_, o, d, t_min, t_max, t, normal);
  const March m = make_march();
  return cast_hills(m, o, d, t_min, t_max, t, normal);
}

Ground::March Ground::make_march() const noexcept {
  March m;
  for (const Wave& w : waves) {
    if (w.a == 0) continue;  // an unused wave adds nothing: skip its sincos in the march
    m.waves[static_cast<std::size_t>(m.count++)] = w;
    m.curvature += std::abs(w.a) * (w.kx * w.kx + w.ky * w.ky);
  }
  m.lipschitz = lipschitz(), m.lo = min_height(), m.hi = max_height();
  return m;
}

void Ground::prepare() noexcept {
  march_ = make_march();
  prepared_ = true;
}

bool Ground::cast_hills(const March& m, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_min,
                        double t_max, double& t, Eigen::Vector3d& normal) const noexcept {
  // Only the part of the ray inside the height band [min, max] can cross the surface.
  const double lo = m.lo, hi = m.hi;
  double a = t_min, b = t_max;
  if (std::abs(d.z()) < 1e-15) {
    if (o.z() > hi) return false;  // level and above every hill
  } else {
    const double t_lo = (lo - o.z()) / d.z(), t_hi = (hi - o.z()) / d.z();
    a = std::max(a, std::min(t_lo, t_hi));
    b = std::min(b, std::max(t_lo, t_hi));
  }
  if (a >= b) return false;
  // Along the ray each wave's phase is linear in s: arg_i(s) = arg0_i + s w_i, so along this
  // ray the gap (ray height above ground) falls at most sum |a_i w_i| - dz per metre, and its
  // rate changes at most sum |a_i| w_i^2 per metre (tighter than the hills' slope and
  // curvature bounds times the ray's horizontal length, which they never exceed).
  const int count = m.count;
  std::array<double, 4> arg0{}, wr{}, amp{};
  std::array<double, 4> cs_now{};  // each wave's cos at the last point evaluated: the normal reuses it
  double fall = -d.z(), curvature = 0;
  for (int i = 0; i < count; ++i) {
    const Wave& w = m.waves[static_cast<std::size_t>(i)];
    const std::size_t k = static_cast<std::size_t>(i);
    arg0[k] = w.kx * o.x() + w.ky * o.y() + w.phase;
    wr[k] = w.kx * d.x() + w.ky * d.y();
    amp[k] = w.a;
    fall += std::abs(w.a * wr[k]);
    curvature += std::abs(w.a) * wr[k] * wr[k];
  }
  if (fall <= 0) return false;  // the ray climbs faster than the ground can along it: never meets it
  const auto gap = [&](double s) {
    double h = base;
    for (int i = 0; i < count; ++i) {
      const std::size_t k = static_cast<std::size_t>(i);
      double sn, cs;
      fast_sincos(arg0[k] + s * wr[k], sn, cs);
      h += amp[k] * sn, cs_now[k] = cs;
    }
    return o.z() + s * d.z() - h;
  };
  // The gap and its rate of descent along the ray, with one sincos per wave.
  const auto gap_rate = [&](double s, double& rate) {
    double h = base, r = -d.z();
    for (int i = 0; i < count; ++i) {
      const std::size_t k = static_cast<std::size_t>(i);
      double sn, cs;
      fast_sincos(arg0[k] + s * wr[k], sn, cs);
      h += amp[k] * sn, r += amp[k] * cs * wr[k], cs_now[k] = cs;
    }
    rate = r;
    return o.z() + s * d.z() - h;
  };
  // The hit at s, with each wave's cos there (from the evaluation at s).
  const auto land = [&](double s, const std::array<double, 4>& cs) {
    double gx = 0, gy = 0;
    for (int i = 0; i < count; ++i) {
      const Wave& w = m.waves[static_cast<std::size_t>(i)];
      const double c = cs[static_cast<std::size_t>(i)];
      gx += w.a * c * w.kx, gy += w.a * c * w.ky;
    }
    t = s;
    normal = Eigen::Vector3d(-gx, -gy, 1.0).normalized();
    return true;
  };
  const double inv_fall = 1 / fall, inv_curvature = curvature > 0 ? 1 / curvature : 0.0;
  double s = a, rate = 0, g = gap_rate(s, rate);
  if (g <= 0) return false;  // starting under the ground: nothing sensible to see
  // Steps never below kMinStep: near grazing the safe step shrinks geometrically, and a
  // crossing shallower than that over 0.2 m is a few millimetres deep on these smooth grounds.
  constexpr double kMinStep = 0.2;
  while (s < b) {
    // The larger of two safe steps: the slope bound alone, and the local descent rate plus
    // the curvature bound (a Newton-like step that lands next to the crossing).
    double safe = g * inv_fall;
    if (curvature > 0) safe = std::max(safe, (std::sqrt(rate * rate + 2 * curvature * g) - rate) * inv_curvature);
    if (g < 1e-5) {  // converged from above to 10 um (the sensor's noise is 2 cm)
      if (s < t_min || s >= t_max) return false;
      return land(s, cs_now);  // cs_now is still from the evaluation at s
    }
    const double step = std::max(safe, kMinStep);
    const double s2 = std::min(s + step, b);
    double rate2 = 0;
    const double g2 = gap_rate(s2, rate2);
    if (g2 <= 0) {
      // Bracketed: gap(l) > 0 >= gap(r). Regula falsi with the Illinois fix converges
      // superlinearly (exactly in one step on a plane: the ramp).
      double l = s, r = s2, gl = g, gr = g2;
      std::array<double, 4> cs_r = cs_now;
      int side = 0;
      for (int i = 0; i < 40 && r - l > 1e-6; ++i) {
        const double mid = l + (r - l) * gl / (gl - gr);
        const double gm = gap(mid);
        if (std::abs(gm) < 1e-5) {
          l = r = mid, cs_r = cs_now;
          break;
        }
        if (gm > 0) {
          l = mid, gl = gm;
          if (side == 1) gr *= 0.5;
          side = 1;
        } else {
          r = mid, gr = gm, cs_r = cs_now;
          if (side == -1) gl *= 0.5;
          side = -1;
        }
      }
      const double root = r;
      if (root < t_min || root >= t_max) return false;
      return land(root, cs_r);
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
