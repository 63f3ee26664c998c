#include "runtime/safety_monitor.hpp"

#include <algorithm>
#include <cmath>

namespace tnr::runtime {

const char* to_string(StopReason r) noexcept {
  switch (r) {
    case StopReason::Operator: return "operator";
    case StopReason::BaseFault: return "base_fault";
    case StopReason::LidarSilent: return "lidar_silent";
    case StopReason::Lost: return "lost";
    case StopReason::Obstacle: return "obstacle";
    case StopReason::OffPath: return "off_path";
  }
  return "?";
}

SafetyMonitor::SafetyMonitor(const SafetyConfig& config, double off_path_m, double decel_m_s2, std::size_t max_stops)
    : config_(config), off_path_m_(off_path_m), decel_m_s2_(std::max(decel_m_s2, 0.1)), records_(max_stops) {}

double SafetyMonitor::stopping_distance_m(double v) const noexcept {
  v = std::abs(v);
  return v * v / (2.0 * decel_m_s2_) + v * config_.reaction_s + config_.obstacle_margin_m;
}

std::uint32_t SafetyMonitor::judge(const SafetyInputs& in) const noexcept {
  std::uint32_t c = 0;
  if (in.operator_stop) c |= bit(StopReason::Operator);
  if (in.base_fault) c |= bit(StopReason::BaseFault);
  if (in.now_s - in.last_lidar_packet_s > config_.lidar_silent_s) c |= bit(StopReason::LidarSilent);
  if (in.lost) c |= bit(StopReason::Lost);
  // Judged at the speed the robot would drive, not only the one it has: a robot standing before
  // an obstacle must not resume towards it.
  if (in.obstacle_distance_m <= stopping_distance_m(std::max(std::abs(in.speed_m_s), in.planned_speed_m_s)))
    c |= bit(StopReason::Obstacle);
  const double left = in.off_path_left_m >= 0 ? in.off_path_left_m : off_path_m_;
  const double right = in.off_path_right_m >= 0 ? in.off_path_right_m : off_path_m_;
  if (in.cross_track_m > left || in.cross_track_m < -right) c |= bit(StopReason::OffPath);
  return c;
}

bool SafetyMonitor::update(const SafetyInputs& in) noexcept {
  causes_ = judge(in);
  const std::uint32_t latching = bit(StopReason::Operator) | bit(StopReason::BaseFault);
  if (!stopped_) {
    if (causes_ == 0) return true;
    stopped_ = true;
    stop_start_s_ = in.now_s;
    clear_since_s_ = -1;
    StopReason first = StopReason::Operator;
    for (std::size_t r = 0; r < kStopReasonCount; ++r)
      if (causes_ & (1u << r)) {
        first = static_cast<StopReason>(r);
        break;
      }
    if (count_ < records_.size()) records_[count_++] = {in.now_s, first, causes_, -1};
    else ++dropped_;
  } else if (count_ > 0 && records_[count_ - 1].duration_s < 0) {
    records_[count_ - 1].causes |= causes_;
  }
  latched_ = latched_ || (causes_ & latching) != 0;
  if (latched_) return false;
  if (causes_ != 0) {
    clear_since_s_ = -1;
    return false;
  }
  if (clear_since_s_ < 0) clear_since_s_ = in.now_s;
  if (in.now_s - clear_since_s_ < config_.resume_after_s) return false;
  stopped_ = false;
  if (count_ > 0 && records_[count_ - 1].duration_s < 0) records_[count_ - 1].duration_s = in.now_s - stop_start_s_;
  return true;
}

}  // namespace tnr::runtime
