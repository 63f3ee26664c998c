#include "runtime/obstacle_corridor.hpp"

#include <algorithm>
#include <cmath>

namespace tnr::runtime {
namespace {
constexpr std::size_t kWholePath = static_cast<std::size_t>(-1);  // point_at over every stretch
}  // namespace

namespace {

// How far across the robot (its base frame's y) the corridor reaches over the horizon: the
// reference path's points ahead, sampled every 0.25 m, widened by the offset, the half-width
// and a margin for the sampling and the tilt. Walls beside the route fall outside it at the
// cost of one transform, not of a search along the path each.
void corridor_y_bounds(const CorridorQuery& q, const loc::TaughtPath& path, const SafetyConfig& c, float& lo,
                       float& hi) noexcept {
  const Eigen::Isometry3d T_map_base = q.T_map_sensor * q.base_from_sensor.inverse();
  const Eigen::Isometry3d T_base_map = T_map_base.inverse();
  const double z = T_map_base.translation().z();
  double y_lo = 0, y_hi = 0;
  for (double s = q.along_m; s <= q.along_m + c.front_m + c.obstacle_horizon_m + 0.25; s += 0.25) {
    const Eigen::Vector2d p = path.point_at(s, kWholePath);
    const double y = (T_base_map * Eigen::Vector3d(p.x(), p.y(), z)).y();
    y_lo = std::min(y_lo, y);
    y_hi = std::max(y_hi, y);
  }
  const double widen = std::abs(q.offset_m) + c.corridor_half_width_m + 0.3;
  lo = static_cast<float>(y_lo - widen);
  hi = static_cast<float>(y_hi + widen);
}

}  // namespace

ObstacleCorridor::ObstacleCorridor(const SafetyConfig& config)
    : config_(config),
      slope_(std::tan(config.max_ground_slope_deg * M_PI / 180.0)),
      ground_(config.front_m + config.obstacle_horizon_m + 1.0,
              config.front_m + config.obstacle_horizon_m + config.corridor_half_width_m + 3.5) {}

// The rule over the points of a scan (sensor frame) and their class (`class_of(i, xy)`, xy the
// point in the map frame): only what passes the cheap box in the base frame is classed.
template <class ClassOf>
ObstacleAhead ObstacleCorridor::scan(std::span<const Eigen::Vector3f> points, ClassOf class_of, const CorridorQuery& q,
                                     const loc::TaughtPath& path) noexcept {
  const SafetyConfig& c = config_;
  ObstacleAhead out;
  const Eigen::Isometry3f base_from_sensor = q.base_from_sensor.cast<float>();
  const Eigen::Isometry3f map_from_sensor = q.T_map_sensor.cast<float>();
  const double reach = c.front_m + c.obstacle_horizon_m;
  float y_lo = 0, y_hi = 0;
  corridor_y_bounds(q, path, c, y_lo, y_hi);
  const auto in_box = [&](const Eigen::Vector3f& b) {
    return b.x() >= 0.0f && b.x() <= reach + 1.0 && b.y() >= y_lo && b.y() <= y_hi;
  };
  // The scan's ground in the box first: every return in it, whatever its class.
  ground_.clear();
  for (const Eigen::Vector3f& p : points)
    if (const Eigen::Vector3f b = base_from_sensor * p; in_box(b)) ground_.add(b);
  for (std::size_t i = 0; i < points.size(); ++i) {
    // A cheap box in the base frame first; the class and the path coordinates only for what is left.
    const Eigen::Vector3f b = base_from_sensor * points[i];
    if (!in_box(b)) continue;
    const Eigen::Vector3f p_map = map_from_sensor * points[i];
    const Eigen::Vector2d xy = p_map.head<2>().cast<double>();
    const mapping::PointClass cls = class_of(i, xy);
    if (cls != mapping::PointClass::Vertical && cls != mapping::PointClass::Edge) continue;
    // On the whole route near the robot, not the current node's stretch: a point metres ahead
    // lies on a later stretch, and the stretches meet within centimetres.
    const loc::TrackCoordinates at = path.locate_near(xy, q.along_m);
    const double ahead = at.along_track - q.along_m - c.front_m;
    if (ahead < -c.front_m || ahead > c.obstacle_horizon_m) continue;
    // The distance to the foot point, not to the foot segment's line: where two stretches meet,
    // the route has a jump of millimetres pointing anywhere, and the line through it passes
    // near points a metre off the route (a door frame 1.3 m to the side measured 0.6 m).
    const double off = std::copysign((xy - path.point_at(at.along_track, kWholePath)).norm(), at.cross_track);
    if (std::abs(off - q.offset_m) > c.corridor_half_width_m) continue;
    // Last, for the few points inside the corridor: up to (2r/0.1 m)^2 bins each.
    const double rise = std::max(0.0, static_cast<double>(b.x())) * slope_;
    const std::optional<float> low = ground_.lowest_near(b, c.ground_radius_m);
    const double height = b.z() - std::min(low ? static_cast<double>(*low) : 0.0, rise);
    if (height < c.obstacle_min_height_m || height > q.robot_height_m) continue;
    ++out.points;
    const double d = std::max(ahead, 0.0);
    if (d < out.distance_m) {
      out.distance_m = d;
      out.nearest_xy = xy;
    }
  }
  if (out.points < static_cast<std::size_t>(std::max(c.obstacle_min_points, 1))) {
    out.distance_m = std::numeric_limits<double>::infinity();
    out.nearest_xy.setZero();
  }
  return out;
}

ObstacleAhead ObstacleCorridor::ahead(const mapping::FeatureCloud& cloud, const CorridorQuery& q,
                                      const loc::TaughtPath& path) noexcept {
  const auto classes = cloud.classes();
  return scan(cloud.points(), [&](std::size_t i, const Eigen::Vector2d&) { return classes[i]; }, q, path);
}

ObstacleAhead ObstacleCorridor::ahead(std::span<const Eigen::Vector3f> points_sensor, const mapping::ElevationMap& map,
                                      const CorridorQuery& q, const loc::TaughtPath& path) noexcept {
  const auto class_of = [&](std::size_t, const Eigen::Vector2d& xy) {
    const auto cell = map.cell_at(xy);
    return cell ? cell->cls : mapping::PointClass::Unknown;
  };
  return scan(points_sensor, class_of, q, path);
}

}  // namespace tnr::runtime
