#pragma once
// A classic CAN frame laid out exactly as Linux's `struct can_frame` (16 bytes: can_id with
// the EFF/RTR/ERR flag bits, len, pad, res, len8_dlc, data[8]), so the SocketCAN driver copies
// it to and from the socket without translation, while firmware_iface stays free of OS headers.
#include <array>
#include <cstdint>
#include <span>

namespace tnr::fw::can {

inline constexpr std::uint32_t kEffFlag = 0x80000000u;  // 29-bit extended id
inline constexpr std::uint32_t kRtrFlag = 0x40000000u;  // remote transmission request
inline constexpr std::uint32_t kErrFlag = 0x20000000u;  // error frame (SocketCAN)
inline constexpr std::uint32_t kEffMask = 0x1FFFFFFFu;
inline constexpr std::uint32_t kSffMask = 0x000007FFu;

struct alignas(8) Frame {
  std::uint32_t can_id = 0;  // id | flags
  std::uint8_t len = 0;      // 0..8
  std::uint8_t pad = 0, res = 0, len8_dlc = 0;
  std::array<std::uint8_t, 8> data{};

  bool extended() const noexcept { return (can_id & kEffFlag) != 0; }
  bool remote() const noexcept { return (can_id & kRtrFlag) != 0; }
  bool error() const noexcept { return (can_id & kErrFlag) != 0; }
  std::uint32_t id() const noexcept { return can_id & (extended() ? kEffMask : kSffMask); }
  std::span<const std::uint8_t> payload() const noexcept { return {data.data(), len > 8 ? 8u : len}; }
};
static_assert(sizeof(Frame) == 16, "must match struct can_frame");

// An extended data frame with `bytes` as payload (at most 8 are used).
Frame make_extended(std::uint32_t id29, std::span<const std::uint8_t> bytes) noexcept;

// Little-endian IEEE-754 float32 / fixed point in a payload (Lynx and Puma are LE).
float load_f32(const std::uint8_t* p) noexcept;
void store_f32(std::uint8_t* p, float v) noexcept;

}  // namespace tnr::fw::can
