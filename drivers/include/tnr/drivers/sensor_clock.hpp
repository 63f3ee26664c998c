#pragma once
// Puts the sensor's own clock (microseconds past the top of the hour, stamped by the
// HDL-32E) onto the record clock (pcap record time or host receive time).
//
// Why: the record clock carries the host's receive jitter (packets batched by the NIC or the
// kernel arrive with the same or out-of-step stamps), so point times taken from it can run
// backwards inside a scan; the sensor clock is steady to the microsecond. Each packet's
// receive delay is positive, so the smallest (record - sensor) seen is the best estimate of
// the clocks' offset; it may creep up at kDriftAllowance to follow a slow drift, and a step
// of more than kResyncThreshold (host clock set, sensor reset) re-anchors it at once.
#include <cstdint>

namespace tnr::drivers {

class SensorClock {
 public:
  static constexpr double kDriftAllowance = 200e-6;  // s/s: crystal drift between the two clocks
  static constexpr double kResyncThreshold = 0.05;   // s

  // The record-clock time of the sensor instant `sensor_us`, given the packet's record stamp.
  double map(std::uint32_t sensor_us, double record_s) noexcept;
  void reset() noexcept { initialised_ = false; }
  double offset_s() const noexcept { return offset_; }

 private:
  bool initialised_ = false;
  std::uint32_t last_us_ = 0;
  double sensor_s_ = 0;  // unwrapped sensor time, seconds since the first packet's hour
  double offset_ = 0;    // record - sensor
};

}  // namespace tnr::drivers
