// Exact ray/primitive intersections. Each test is closed form; the only tolerance is the one
// that declares a ray parallel to a face (it then cannot enter through that face).
#include "world_primitives.hpp"

#include <Eigen/Geometry>  // cross
#include <algorithm>
#include <cmath>
#include <limits>

namespace tnr::sim {
namespace {

constexpr double kParallel = 1e-15;

// Distance from a point to the segment a-b in 2D.
double segment_distance(double px, double py, double ax, double ay, double bx, double by) noexcept {
  const double ex = bx - ax, ey = by - ay;
  const double len2 = ex * ex + ey * ey;
  double s = len2 > 0 ? ((px - ax) * ex + (py - ay) * ey) / len2 : 0.0;
  s = std::clamp(s, 0.0, 1.0);
  return std::hypot(px - (ax + s * ex), py - (ay + s * ey));
}

bool overlaps(double a0, double a1, double b0, double b1) noexcept { return a0 <= b1 && b0 <= a1; }

}  // namespace

Primitive make_box(const Eigen::Vector3d& center, const Eigen::Vector3d& half, double yaw, double reflectivity) {
  Primitive p;
  p.kind = PrimitiveKind::box;
  p.center = center;
  p.size = half;
  p.cos_yaw = std::cos(yaw);
  p.sin_yaw = std::sin(yaw);
  p.reflectivity = reflectivity;
  return p;
}

Primitive make_rect(const Eigen::Vector3d& center, const Eigen::Vector3d& u, const Eigen::Vector3d& v,
                    double half_u, double half_v, double reflectivity) {
  Primitive p;
  p.kind = PrimitiveKind::rect;
  p.center = center;
  p.u = u.normalized();
  p.v = v.normalized();
  p.n = p.u.cross(p.v).normalized();
  p.size = {half_u, half_v, 0.0};
  p.reflectivity = reflectivity;
  return p;
}

Primitive make_wall(double x0, double y0, double x1, double y1, double z0, double z1, double reflectivity) {
  const Eigen::Vector3d a(x0, y0, z0), b(x1, y1, z1);
  const Eigen::Vector3d u(x1 - x0, y1 - y0, 0.0);
  return make_rect(0.5 * (a + b), u, Eigen::Vector3d::UnitZ(), 0.5 * u.norm(), 0.5 * (z1 - z0), reflectivity);
}

Primitive make_cylinder(double x, double y, double radius, double z0, double z1, double reflectivity) {
  Primitive p;
  p.kind = PrimitiveKind::cylinder;
  p.center = {x, y, 0.5 * (z0 + z1)};
  p.size = {radius, z0, z1};
  p.reflectivity = reflectivity;
  return p;
}

Primitive make_sphere(const Eigen::Vector3d& center, double radius, double reflectivity) {
  Primitive p;
  p.kind = PrimitiveKind::sphere;
  p.center = center;
  p.size = {radius, 0.0, 0.0};
  p.reflectivity = reflectivity;
  return p;
}

namespace {

bool intersect_box(const Primitive& p, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_min,
                   double t_max, double& t, Eigen::Vector3d& normal) noexcept {
  // Into the box's frame: yaw about z only, so z passes through.
  const double rx = o.x() - p.center.x(), ry = o.y() - p.center.y();
  const double lo[3] = {p.cos_yaw * rx + p.sin_yaw * ry, -p.sin_yaw * rx + p.cos_yaw * ry, o.z() - p.center.z()};
  const double ld[3] = {p.cos_yaw * d.x() + p.sin_yaw * d.y(), -p.sin_yaw * d.x() + p.cos_yaw * d.y(), d.z()};
  double t_near = -std::numeric_limits<double>::infinity(), t_far = std::numeric_limits<double>::infinity();
  int axis_near = -1, axis_far = -1;
  for (int i = 0; i < 3; ++i) {
    const double h = p.size[i];
    if (std::abs(ld[i]) < kParallel) {
      if (std::abs(lo[i]) > h) return false;
      continue;
    }
    const double inv = 1.0 / ld[i];
    double t1 = (-h - lo[i]) * inv, t2 = (h - lo[i]) * inv;
    if (t1 > t2) std::swap(t1, t2);
    if (t1 > t_near) t_near = t1, axis_near = i;
    if (t2 < t_far) t_far = t2, axis_far = i;
    if (t_near > t_far) return false;
  }
  // Entering from outside hits the near face; from inside (a room), the far one.
  const bool outside = t_near >= t_min;
  const double th = outside ? t_near : t_far;
  const int axis = outside ? axis_near : axis_far;
  if (axis < 0 || th < t_min || th >= t_max) return false;
  double ln[3] = {0, 0, 0};
  ln[axis] = ld[axis] > 0 ? -1.0 : 1.0;  // against the ray: the side it sees
  t = th;
  normal = {p.cos_yaw * ln[0] - p.sin_yaw * ln[1], p.sin_yaw * ln[0] + p.cos_yaw * ln[1], ln[2]};
  return true;
}

bool intersect_rect(const Primitive& p, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_min,
                    double t_max, double& t, Eigen::Vector3d& normal) noexcept {
  const double denom = d.dot(p.n);
  if (std::abs(denom) < 1e-12) return false;  // in the plane or parallel: nothing to see
  const double th = (p.center - o).dot(p.n) / denom;
  if (th < t_min || th >= t_max) return false;
  const Eigen::Vector3d q = o + th * d - p.center;
  if (std::abs(q.dot(p.u)) > p.size.x() || std::abs(q.dot(p.v)) > p.size.y()) return false;
  t = th;
  normal = denom < 0 ? p.n : Eigen::Vector3d(-p.n);
  return true;
}

bool intersect_cylinder(const Primitive& p, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_min,
                        double t_max, double& t, Eigen::Vector3d& normal) noexcept {
  const double r = p.size.x(), z0 = p.size.y(), z1 = p.size.z();
  const double ox = o.x() - p.center.x(), oy = o.y() - p.center.y();
  double best = t_max;
  bool found = false;
  const double a = d.x() * d.x() + d.y() * d.y();
  if (a > kParallel) {
    const double b = ox * d.x() + oy * d.y();
    const double c = ox * ox + oy * oy - r * r;
    const double disc = b * b - a * c;
    if (disc >= 0) {
      const double s = std::sqrt(disc);
      for (const double th : {(-b - s) / a, (-b + s) / a}) {
        if (th < t_min || th >= best) continue;
        const double z = o.z() + th * d.z();
        if (z < z0 || z > z1) continue;
        Eigen::Vector3d nn((ox + th * d.x()) / r, (oy + th * d.y()) / r, 0.0);
        if (nn.dot(d) > 0) nn = -nn;
        best = th, normal = nn, found = true;
        break;  // the roots are ordered: the first valid one is the nearest side hit
      }
    }
  }
  if (std::abs(d.z()) > kParallel) {
    for (const double zc : {z0, z1}) {
      const double th = (zc - o.z()) / d.z();
      if (th < t_min || th >= best) continue;
      const double px = ox + th * d.x(), py = oy + th * d.y();
      if (px * px + py * py > r * r) continue;
      best = th, normal = {0.0, 0.0, d.z() > 0 ? -1.0 : 1.0}, found = true;
    }
  }
  if (found) t = best;
  return found;
}

bool intersect_sphere(const Primitive& p, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_min,
                      double t_max, double& t, Eigen::Vector3d& normal) noexcept {
  const double r = p.size.x();
  const Eigen::Vector3d oc = o - p.center;
  const double b = oc.dot(d);
  const double c = oc.squaredNorm() - r * r;
  const double disc = b * b - c;
  if (disc < 0) return false;
  const double s = std::sqrt(disc);
  double th = -b - s;
  if (th < t_min) th = -b + s;  // inside: the far side
  if (th < t_min || th >= t_max) return false;
  Eigen::Vector3d nn = (oc + th * d) / r;
  if (nn.dot(d) > 0) nn = -nn;
  t = th;
  normal = nn;
  return true;
}

}  // namespace

bool intersect(const Primitive& p, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_min, double t_max,
               double& t, Eigen::Vector3d& normal) noexcept {
  switch (p.kind) {
    case PrimitiveKind::box: return intersect_box(p, o, d, t_min, t_max, t, normal);
    case PrimitiveKind::rect: return intersect_rect(p, o, d, t_min, t_max, t, normal);
    case PrimitiveKind::cylinder: return intersect_cylinder(p, o, d, t_min, t_max, t, normal);
    case PrimitiveKind::sphere: return intersect_sphere(p, o, d, t_min, t_max, t, normal);
  }
  return false;
}

Bounds bounds(const Primitive& p) noexcept {
  const Eigen::Vector3d& c = p.center;
  switch (p.kind) {
    case PrimitiveKind::box: {
      const double ex = std::abs(p.cos_yaw) * p.size.x() + std::abs(p.sin_yaw) * p.size.y();
      const double ey = std::abs(p.sin_yaw) * p.size.x() + std::abs(p.cos_yaw) * p.size.y();
      return {c.x() - ex, c.y() - ey, c.z() - p.size.z(), c.x() + ex, c.y() + ey, c.z() + p.size.z()};
    }
    case PrimitiveKind::rect: {
      const Eigen::Vector3d e = p.u.cwiseAbs() * p.size.x() + p.v.cwiseAbs() * p.size.y();
      return {c.x() - e.x(), c.y() - e.y(), c.z() - e.z(), c.x() + e.x(), c.y() + e.y(), c.z() + e.z()};
    }
    case PrimitiveKind::cylinder: {
      const double r = p.size.x();
      return {c.x() - r, c.y() - r, p.size.y(), c.x() + r, c.y() + r, p.size.z()};
    }
    case PrimitiveKind::sphere: {
      const double r = p.size.x();
      return {c.x() - r, c.y() - r, c.z() - r, c.x() + r, c.y() + r, c.z() + r};
    }
  }
  return {0, 0, 0, 0, 0, 0};
}

double footprint_distance(const Primitive& p, double x, double y, double z_lo, double z_hi) noexcept {
  constexpr double inf = std::numeric_limits<double>::infinity();
  const Bounds b = bounds(p);
  if (!overlaps(b.z0, b.z1, z_lo, z_hi)) return inf;
  const double rx = x - p.center.x(), ry = y - p.center.y();
  switch (p.kind) {
    case PrimitiveKind::box: {
      const double lx = p.cos_yaw * rx + p.sin_yaw * ry, ly = -p.sin_yaw * rx + p.cos_yaw * ry;
      return std::hypot(std::max(std::abs(lx) - p.size.x(), 0.0), std::max(std::abs(ly) - p.size.y(), 0.0));
    }
    case PrimitiveKind::rect: {
      // The footprint is the parallelogram spanned by the half axes' horizontal parts.
      const double ax = p.u.x() * p.size.x(), ay = p.u.y() * p.size.x();
      const double bx = p.v.x() * p.size.y(), by = p.v.y() * p.size.y();
      const double det = ax * by - ay * bx;
      if (std::abs(det) > 1e-12) {
        const double s = (rx * by - ry * bx) / det, q = (ax * ry - ay * rx) / det;
        if (std::abs(s) <= 1 && std::abs(q) <= 1) return 0.0;
      }
      const double cx[4] = {ax + bx, ax - bx, -ax - bx, -ax + bx}, cy[4] = {ay + by, ay - by, -ay - by, -ay + by};
      double best = inf;
      for (int i = 0; i < 4; ++i)
        best = std::min(best, segment_distance(rx, ry, cx[i], cy[i], cx[(i + 1) % 4], cy[(i + 1) % 4]));
      return best;
    }
    case PrimitiveKind::cylinder: return std::max(std::hypot(rx, ry) - p.size.x(), 0.0);
    case PrimitiveKind::sphere: {
      // The widest slice of the sphere inside the height band.
      const double r = p.size.x();
      const double zn = std::clamp(p.center.z(), z_lo, z_hi);
      const double slice = std::sqrt(std::max(r * r - (zn - p.center.z()) * (zn - p.center.z()), 0.0));
      return std::max(std::hypot(rx, ry) - slice, 0.0);
    }
  }
  return inf;
}

}  // namespace tnr::sim
