#pragma once
// One lidar revolution as structure-of-arrays, with a capacity fixed at construction.
// Every array is sized once; push() writes in place and never allocates, so a scan buffer
// can be reused for the whole run (docs/DESIGN.md "Fixed memory"). Axes: x forward, y left, z up.
#include <cstddef>
#include <array>
#include <cstdint>
#include <span>
#include <vector>

namespace tnr::fw {

// Which echo a point is. `Both`: in dual-return mode the last and the strongest echo were
// the same, and the point is emitted once.
enum class ReturnKind : std::uint8_t { Strongest = 0, Last = 1, Both = 2 };
const char* to_string(ReturnKind k) noexcept;

struct ScanPoint {
  float x = 0, y = 0, z = 0;
  float distance = 0;     // metres, after the distance correction
  float azimuth_deg = 0;  // the firing's own (interpolated) azimuth, 0..360, clockwise from +x
  double time_s = 0;      // on the capture's record clock
  std::uint8_t intensity = 0;
  std::uint8_t laser = 0;  // laser id in firing order, 0..31
  std::uint8_t ring = 0;   // rank by elevation, 0 = lowest beam
  ReturnKind ret = ReturnKind::Strongest;
};

// Why a scan ended where it did.
enum class ScanEnd : std::uint8_t {
  Open,         // still being filled
  Cut,          // the next firing sequence passed the cut azimuth (a normal revolution boundary)
  Gap,          // a large gap in packets (sensor silent, clock jump): the next scan starts fresh
  Capacity,     // the buffer was full (e.g. a stalled rotor never reaching the cut angle)
  EndOfStream,  // the source ended
  ModeChange,   // the return mode changed mid-revolution
};
const char* to_string(ScanEnd e) noexcept;

struct ScanInfo {
  std::uint64_t sequence = 0;    // 0, 1, 2, ... in assembly order
  double start_time_s = 0;       // time of the first point (record clock)
  double end_time_s = 0;         // time of the last point
  bool starts_at_cut = false;    // the first firing sequence was the one that passed the cut
  ScanEnd end = ScanEnd::Open;
  std::uint32_t packets = 0;     // data packets that contributed firing sequences
  std::uint32_t gaps = 0;        // discontinuities from lost packets inside this scan
  std::uint32_t lost_packets = 0;  // estimated number of packets missing inside this scan
  std::uint16_t first_azimuth = 0, last_azimuth = 0;  // of the first/last firing sequence, 0.01 deg
  std::uint8_t return_mode = 0;  // the packets' return-mode byte (0x37/0x38/0x39)
  // The sensor's mean specific force (m/s^2, its own frame: +g on z at rest upright) over the
  // position packets received while this scan was assembled (the HDL-32E's accelerometers,
  // fw::hdl32e::specific_force), and how many there were: 0 when the stream has none.
  std::array<float, 3> specific_force_m_s2{};
  std::uint16_t imu_packets = 0;

  // A whole revolution: it began at the cut and ended at the next one.
  bool complete() const noexcept { return starts_at_cut && end == ScanEnd::Cut; }
};

class Scan {
 public:
  explicit Scan(std::size_t capacity);

  std::size_t size() const noexcept { return size_; }
  std::size_t capacity() const noexcept { return capacity_; }
  bool empty() const noexcept { return size_ == 0; }
  bool full() const noexcept { return size_ == capacity_; }

  // Forgets the points and the info; keeps the storage.
  void clear() noexcept;
  // Appends a point; false (and nothing written) when the scan is full.
  inline bool push(const ScanPoint& p) noexcept;
  ScanPoint point(std::size_t i) const noexcept;

  // Bulk append, for decoders: the columns from the current end on. Write at most room()
  // points there (time offsets relative to info().start_time_s, which must be set while the
  // scan is empty), then commit() them.
  struct Tail {
    float *x, *y, *z, *distance, *azimuth_deg, *time_offset;
    std::uint8_t *intensity, *laser, *ring;
    ReturnKind* ret;
  };
  Tail tail() noexcept {
    return {x_.data() + size_,        y_.data() + size_,         z_.data() + size_,
            distance_.data() + size_, azimuth_.data() + size_,   time_offset_.data() + size_,
            intensity_.data() + size_, laser_.data() + size_,    ring_.data() + size_,
            ret_.data() + size_};
  }
  std::size_t room() const noexcept { return capacity_ - size_; }
  void commit(std::size_t n, double end_time_s) noexcept {
    size_ += n;
    info_.end_time_s = end_time_s;
  }

  std::span<const float> x() const noexcept { return {x_.data(), size_}; }
  std::span<const float> y() const noexcept { return {y_.data(), size_}; }
  std::span<const float> z() const noexcept { return {z_.data(), size_}; }
  std::span<const float> distance() const noexcept { return {distance_.data(), size_}; }
  std::span<const float> azimuth_deg() const noexcept { return {azimuth_.data(), size_}; }
  // Seconds after info().start_time_s.
  std::span<const float> time_offset() const noexcept { return {time_offset_.data(), size_}; }
  std::span<const std::uint8_t> intensity() const noexcept { return {intensity_.data(), size_}; }
  std::span<const std::uint8_t> laser() const noexcept { return {laser_.data(), size_}; }
  std::span<const std::uint8_t> ring() const noexcept { return {ring_.data(), size_}; }
  std::span<const ReturnKind> ret() const noexcept { return {ret_.data(), size_}; }

  ScanInfo& info() noexcept { return info_; }
  const ScanInfo& info() const noexcept { return info_; }

  // Bytes held by the arrays (the fixed footprint).
  std::size_t footprint_bytes() const noexcept;

  // Exchanges contents in O(1) without allocating (both must have been built, any capacity).
  void swap(Scan& other) noexcept;

 private:
  std::size_t capacity_ = 0;
  std::size_t size_ = 0;
  std::vector<float> x_, y_, z_, distance_, azimuth_, time_offset_;
  std::vector<std::uint8_t> intensity_, laser_, ring_;
  std::vector<ReturnKind> ret_;
  ScanInfo info_;
};

inline bool Scan::push(const ScanPoint& p) noexcept {
  if (size_ == capacity_) return false;
  if (size_ == 0) info_.start_time_s = p.time_s;
  info_.end_time_s = p.time_s;
  const std::size_t i = size_++;
  x_[i] = p.x;
  y_[i] = p.y;
  z_[i] = p.z;
  distance_[i] = p.distance;
  azimuth_[i] = p.azimuth_deg;
  time_offset_[i] = static_cast<float>(p.time_s - info_.start_time_s);
  intensity_[i] = p.intensity;
  laser_[i] = p.laser;
  ring_[i] = p.ring;
  ret_[i] = p.ret;
  return true;
}

}  // namespace tnr::fw
