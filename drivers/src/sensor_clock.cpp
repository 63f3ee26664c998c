#include "tnr/drivers/sensor_clock.hpp"

#include <algorithm>
#include <cmath>

#include "tnr/firmware_iface/hdl32e_data_packet.hpp"

namespace tnr::drivers {

double SensorClock::map(std::uint32_t sensor_us, double record_s) noexcept {
  constexpr std::uint32_t kHour = fw::hdl32e::kMicrosecondsPerHour;
  if (!initialised_) {
    initialised_ = true;
    last_us_ = sensor_us % kHour;
    sensor_s_ = last_us_ * 1e-6;
    offset_ = record_s - sensor_s_;
    return record_s;
  }
  const std::uint32_t us = sensor_us % kHour;
  const std::uint32_t forward = (us + kHour - last_us_) % kHour;
  if (forward > kHour / 2) {
    // The sensor clock went backwards: start again from this packet.
    initialised_ = false;
    return map(sensor_us, record_s);
  }
  const double elapsed = forward * 1e-6;
  sensor_s_ += elapsed;
  last_us_ = us;
  const double candidate = record_s - sensor_s_;
  if (std::abs(candidate - offset_) > kResyncThreshold)
    offset_ = candidate;
  else
    offset_ = std::min(offset_ + kDriftAllowance * elapsed, candidate);
  return sensor_s_ + offset_;
}

}  // namespace tnr::drivers
