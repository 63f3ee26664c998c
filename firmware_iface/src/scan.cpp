#include "tnr/firmware_iface/scan.hpp"

#include <utility>

namespace tnr::fw {

const char* to_string(ReturnKind k) noexcept {
  switch (k) {
    case ReturnKind::Strongest: return "strongest";
    case ReturnKind::Last: return "last";
    case ReturnKind::Both: return "both";
  }
  return "unknown";
}

const char* to_string(ScanEnd e) noexcept {
  switch (e) {
    case ScanEnd::Open: return "open";
    case ScanEnd::Cut: return "cut";
    case ScanEnd::Gap: return "gap";
    case ScanEnd::Capacity: return "capacity";
    case ScanEnd::EndOfStream: return "end_of_stream";
    case ScanEnd::ModeChange: return "mode_change";
  }
  return "unknown";
}

Scan::Scan(std::size_t capacity)
    : capacity_(capacity),
      x_(capacity), y_(capacity), z_(capacity), distance_(capacity), azimuth_(capacity), time_offset_(capacity),
      intensity_(capacity), laser_(capacity), ring_(capacity), ret_(capacity) {}

void Scan::clear() noexcept {
  size_ = 0;
  info_ = ScanInfo{};
}

ScanPoint Scan::point(std::size_t i) const noexcept {
  ScanPoint p;
  p.x = x_[i];
  p.y = y_[i];
  p.z = z_[i];
  p.distance = distance_[i];
  p.azimuth_deg = azimuth_[i];
  p.time_s = info_.start_time_s + static_cast<double>(time_offset_[i]);
  p.intensity = intensity_[i];
  p.laser = laser_[i];
  p.ring = ring_[i];
  p.ret = ret_[i];
  return p;
}

std::size_t Scan::footprint_bytes() const noexcept {
  return capacity_ * (6 * sizeof(float) + 3 * sizeof(std::uint8_t) + sizeof(ReturnKind));
}

void Scan::swap(Scan& other) noexcept {
  using std::swap;
  swap(capacity_, other.capacity_);
  swap(size_, other.size_);
  x_.swap(other.x_);
  y_.swap(other.y_);
  z_.swap(other.z_);
  distance_.swap(other.distance_);
  azimuth_.swap(other.azimuth_);
  time_offset_.swap(other.time_offset_);
  intensity_.swap(other.intensity_);
  laser_.swap(other.laser_);
  ring_.swap(other.ring_);
  ret_.swap(other.ret_);
  swap(info_, other.info_);
}

}  // namespace tnr::fw
