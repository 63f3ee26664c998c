#pragma once
// A lidar datagram as the sources hand it on: fixed size, copied into caller memory
// (uORB style), so reading a packet never allocates.
#include <array>
#include <cstdint>
#include <span>

#include "tnr/firmware_iface/hdl32e_data_packet.hpp"
#include "tnr/firmware_iface/hdl32e_position_packet.hpp"

namespace tnr::drivers {

enum class LidarPacketKind : std::uint8_t { Data, Position };

struct LidarPacket {
  LidarPacketKind kind = LidarPacketKind::Data;
  double stamp_s = 0;            // record clock: pcap record time, or host receive time (UTC) when live
  std::uint32_t source_ip = 0;   // IPv4, host byte order
  std::uint32_t dest_ip = 0;     // IPv4, host byte order
  std::uint16_t source_port = 0;
  std::uint16_t dest_port = 0;
  std::uint16_t size = 0;        // payload bytes: 1206 (data) or 512 (position)
  std::array<std::uint8_t, fw::hdl32e::kDataPacketSize> bytes{};

  std::span<const std::uint8_t> payload() const noexcept { return {bytes.data(), size}; }
};

}  // namespace tnr::drivers
