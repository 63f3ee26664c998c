#pragma once
// CAN frames for the protocol and bus tests: built from an id and bytes, compared bytewise.
#include <cstdint>
#include <cstring>
#include <ctime>
#include <initializer_list>

#include "tnr/firmware_iface/can_frame.hpp"

namespace tnr::test {

inline constexpr std::uint32_t kEff = fw::can::kEffFlag, kRtr = fw::can::kRtrFlag, kErr = fw::can::kErrFlag;

inline fw::can::Frame frame(std::uint32_t can_id, std::initializer_list<std::uint8_t> bytes = {}) {
  fw::can::Frame f;
  f.can_id = can_id;
  f.len = static_cast<std::uint8_t>(bytes.size());
  std::size_t i = 0;
  for (const std::uint8_t b : bytes) f.data[i++] = b;
  return f;
}

// The whole struct, padding included (what crossed a socket).
inline bool same(const fw::can::Frame& a, const fw::can::Frame& b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// CLOCK_REALTIME in seconds (the kernel's receive stamps are on it).
inline double utc_now_s() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) * 1e-9;
}

}  // namespace tnr::test
