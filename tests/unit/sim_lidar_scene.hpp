#pragma once
// Test support for the HDL-32E simulator: analytic surfaces (planes, vertical cylinders) with
// exact ray casts, and simple trajectories, so the sensor model is checked against geometry
// known in closed form rather than against the procedural worlds.
#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "geometry.hpp"

namespace tnr::sim::testing {

struct AnalyticPlane {  // n . x = offset, n unit
  Eigen::Vector3d n;
  double offset = 0;
  double reflectivity = 0.5;
};

struct AnalyticCylinder {  // vertical, infinite
  double cx = 0, cy = 0, radius = 1;
  double reflectivity = 0.5;
};

class AnalyticScene {
 public:
  std::vector<AnalyticPlane> planes;
  std::vector<AnalyticCylinder> cylinders;

  // Surfaces are numbered planes first, then cylinders.
  bool cast(const Ray& r, double /*t*/, double min_range, double max_range, Hit& hit) const noexcept {
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < planes.size(); ++i) {
      const AnalyticPlane& p = planes[i];
      const double dn = p.n.dot(r.direction);
      if (std::abs(dn) < 1e-12) continue;
      const double t = (p.offset - p.n.dot(r.origin)) / dn;
      if (t >= min_range && t <= max_range && t < best) {
        best = t;
        hit.range = t;
        hit.reflectivity = p.reflectivity;
        hit.normal = dn < 0 ? p.n : Eigen::Vector3d(-p.n);
        hit.surface = static_cast<std::uint32_t>(i);
      }
    }
    for (std::size_t i = 0; i < cylinders.size(); ++i) {
      const AnalyticCylinder& c = cylinders[i];
      const double ox = r.origin.x() - c.cx, oy = r.origin.y() - c.cy;
      const double dx = r.direction.x(), dy = r.direction.y();
      const double a = dx * dx + dy * dy;
      if (a < 1e-12) continue;
      const double b = 2 * (ox * dx + oy * dy), cc = ox * ox + oy * oy - c.radius * c.radius;
      const double disc = b * b - 4 * a * cc;
      if (disc < 0) continue;
      const double sq = std::sqrt(disc);
      for (double t : {(-b - sq) / (2 * a), (-b + sq) / (2 * a)}) {
        if (t >= min_range && t <= max_range && t < best) {
          best = t;
          hit.range = t;
          hit.reflectivity = c.reflectivity;
          Eigen::Vector3d n(ox + t * dx, oy + t * dy, 0);
          n.normalize();
          hit.normal = n.dot(r.direction) < 0 ? n : Eigen::Vector3d(-n);
          hit.surface = static_cast<std::uint32_t>(planes.size() + i);
          break;
        }
      }
    }
    return best < std::numeric_limits<double>::infinity();
  }
};

// Constant velocity, no rotation: the lidar at `origin + velocity (t - start)`.
class LinearTrajectory final : public SensorTrajectory {
 public:
  LinearTrajectory(double start, double end, Eigen::Vector3d origin, Eigen::Vector3d velocity)
      : start_(start), end_(end), origin_(origin), velocity_(velocity) {}
  Eigen::Isometry3d lidar_pose(double t) const noexcept override {
    Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
    p.translation() = origin_ + velocity_ * (t - start_);
    return p;
  }
  double start_s() const noexcept override { return start_; }
  double end_s() const noexcept override { return end_; }

 private:
  double start_, end_;
  Eigen::Vector3d origin_, velocity_;
};

}  // namespace tnr::sim::testing
