#include "tnr/firmware_iface/hdl32e_data_packet.hpp"

#include "tnr/firmware_iface/byte_order.hpp"

namespace tnr::fw::hdl32e {
namespace {
constexpr std::size_t kTimestampOffset = 1200;
constexpr std::size_t kReturnModeOffset = 1204;
constexpr std::size_t kProductIdOffset = 1205;
}  // namespace

const char* to_string(ReturnMode m) noexcept {
  switch (m) {
    case ReturnMode::Strongest: return "strongest";
    case ReturnMode::Last: return "last";
    case ReturnMode::Dual: return "dual";
  }
  return "unknown";
}

const char* to_string(DataPacketStatus s) noexcept {
  switch (s) {
    case DataPacketStatus::Ok: return "ok";
    case DataPacketStatus::WrongSize: return "wrong size";
    case DataPacketStatus::BadBlockFlag: return "bad block flag";
  }
  return "unknown";
}

DataPacketStatus parse_data_packet(std::span<const std::uint8_t> bytes, DataPacket& out) noexcept {
  if (bytes.size() != kDataPacketSize) return DataPacketStatus::WrongSize;
  const std::uint8_t* p = bytes.data();
  for (int b = 0; b < kBlocksPerPacket; ++b) {
    const std::uint8_t* blk = p + kBlockSize * static_cast<std::size_t>(b);
    Block& block = out.blocks[static_cast<std::size_t>(b)];
    block.flag = load_le16(blk);
    if (block.flag != kBlockFlag) return DataPacketStatus::BadBlockFlag;
    block.azimuth = load_le16(blk + 2);
    for (int j = 0; j < kLasersPerBlock; ++j) {
      const std::uint8_t* ch = blk + 4 + 3 * j;
      block.distance[static_cast<std::size_t>(j)] = load_le16(ch);
      block.intensity[static_cast<std::size_t>(j)] = ch[2];
    }
  }
  out.timestamp_us = load_le32(p + kTimestampOffset);
  out.return_mode = p[kReturnModeOffset];
  out.product_id = p[kProductIdOffset];
  return DataPacketStatus::Ok;
}

void encode_data_packet(const DataPacket& packet, std::span<std::uint8_t, kDataPacketSize> out) noexcept {
  std::uint8_t* p = out.data();
  for (int b = 0; b < kBlocksPerPacket; ++b) {
    std::uint8_t* blk = p + kBlockSize * static_cast<std::size_t>(b);
    const Block& block = packet.blocks[static_cast<std::size_t>(b)];
    store_le16(blk, block.flag);
    store_le16(blk + 2, block.azimuth);
    for (int j = 0; j < kLasersPerBlock; ++j) {
      std::uint8_t* ch = blk + 4 + 3 * j;
      store_le16(ch, block.distance[static_cast<std::size_t>(j)]);
      ch[2] = block.intensity[static_cast<std::size_t>(j)];
    }
  }
  store_le32(p + kTimestampOffset, packet.timestamp_us);
  p[kReturnModeOffset] = packet.return_mode;
  p[kProductIdOffset] = packet.product_id;
}

}  // namespace tnr::fw::hdl32e
