#include "runtime/path_tracker.hpp"

#include <algorithm>
#include <cmath>

namespace tnr::runtime {

PathTracker::PathTracker(const TrackerConfig& config, const loc::TaughtPath& path, SpeedProfile profile, double offset_m)
    : config_(config), path_(path), profile_(std::move(profile)), offset_m_(offset_m) {}

double PathTracker::speed_for(double along_m, double curvature_per_m, double remaining_m,
                              double heading_error_rad) const noexcept {
  const TrackerConfig& c = config_;
  double v = c.max_speed_m_s;
  if (!profile_.empty()) v = std::min(v, std::max(profile_.at(along_m), c.min_speed_m_s));
  if (std::abs(curvature_per_m) > 1e-6) v = std::min(v, std::sqrt(c.max_lateral_accel_m_s2 / std::abs(curvature_per_m)));
  // Brake to the end at a constant deceleration; creep the last centimetres.
  v = std::min(v, std::max(std::sqrt(2.0 * c.decel_m_s2 * std::max(remaining_m, 0.0)), 0.1));
  // Far off heading (a start turned away from the path): slow down while the law turns.
  return v * std::clamp(std::cos(heading_error_rad), 0.25, 1.0);
}

TrackerCommand PathTracker::step(const Eigen::Vector2d& position, double yaw_rad, std::size_t span,
                                 double along_hint_m, int laps_after) const noexcept {
  TrackerCommand out;
  if (path_.empty()) {
    out.completed = true;
    return out;
  }
  out.track = path_.locate_in_span(position, along_hint_m, span);
  const double s = out.track.along_track;
  out.remaining_m = path_.end_along() - s + std::max(laps_after, 0) * path_.length();
  const loc::PathDirection dir = path_.direction_at(s, span, config_.direction_window_m);
  const double offset = offset_at(span);
  out.lateral_error_m = out.track.cross_track - offset;
  out.heading_error_rad = std::remainder(yaw_rad - dir.heading_rad, 2.0 * M_PI);
  // The reference is the taught path shifted sideways: on a bend its radius is 1/kappa - offset.
  const double k = dir.curvature_per_m;
  const double shrink = 1.0 - k * offset;
  out.curvature_per_m = shrink > 0.2 ? k / shrink : k / 0.2;
  if (out.remaining_m <= config_.end_tolerance_m) {
    out.completed = true;
    return out;
  }
  const double v = speed_for(s, out.curvature_per_m, out.remaining_m, out.heading_error_rad);
  out.v_m_s = v;
  out.w_rad_s = v * (out.curvature_per_m - config_.gain_lateral_per_m2 * out.lateral_error_m -
                     config_.gain_heading_per_m * std::sin(out.heading_error_rad));
  return out;
}

}  // namespace tnr::runtime
