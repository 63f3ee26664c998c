#include "tnr/firmware_iface/can_frame.hpp"

#include <algorithm>
#include <bit>

#include "tnr/firmware_iface/byte_order.hpp"

namespace tnr::fw::can {

Frame make_extended(std::uint32_t id29, std::span<const std::uint8_t> bytes) noexcept {
  Frame f;
  f.can_id = kEffFlag | (id29 & kEffMask);
  const std::size_t n = std::min<std::size_t>(bytes.size(), f.data.size());
  f.len = static_cast<std::uint8_t>(n);
  std::copy_n(bytes.begin(), n, f.data.begin());
  return f;
}

// Byte by byte through the LE helpers and bit_cast: no aliasing or alignment assumptions, and
// the same result on a big-endian host (the Lynx and Puma wire order is little-endian).
float load_f32(const std::uint8_t* p) noexcept { return std::bit_cast<float>(load_le32(p)); }

void store_f32(std::uint8_t* p, float v) noexcept { store_le32(p, std::bit_cast<std::uint32_t>(v)); }

}  // namespace tnr::fw::can
