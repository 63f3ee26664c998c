#include "tnr/drivers/base_kinematics.hpp"

#include <algorithm>
#include <cmath>

namespace tnr::drivers {

WheelSpeeds wheel_speeds_for(double v, double w, const BaseGeometry& g) noexcept {
  const double half = 0.5 * g.effective_track();
  const double left = (v - w * half) / g.wheel_radius_m;
  const double right = (v + w * half) / g.wheel_radius_m;
  return {left, left, right, right};
}

void body_twist_from(double left, double right, const BaseGeometry& g, double& v, double& w) noexcept {
  v = 0.5 * (left + right) * g.wheel_radius_m;
  w = (right - left) * g.wheel_radius_m / g.effective_track();
}

bool TwistLimiter::step(double v_target, double w_target, double dt_s, const BaseLimits& l) noexcept {
  if (!std::isfinite(v_target) || !std::isfinite(w_target) || !std::isfinite(dt_s)) return false;
  v_target = std::clamp(v_target, -l.max_v_m_s, l.max_v_m_s);
  w_target = std::clamp(w_target, -l.max_w_rad_s, l.max_w_rad_s);
  const double dt = std::max(dt_s, 0.0);
  const double dv = l.max_a_m_s2 * dt, dw = l.max_alpha_rad_s2 * dt;
  v = std::clamp(v_target, v - dv, v + dv);
  w = std::clamp(w_target, w - dw, w + dw);
  return true;
}

}  // namespace tnr::drivers
