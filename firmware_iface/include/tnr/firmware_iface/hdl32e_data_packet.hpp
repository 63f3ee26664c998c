#pragma once
// Velodyne HDL-32E data packet: the 1206-byte UDP payload sent to port 2368.
// Layout (docs/protocols.md 1.1; HDL-32E User's Manual p19-20):
//   12 blocks x 100 B: u16 flag 0xEEFF, u16 azimuth (0.01 deg), 32 x {u16 distance (2 mm), u8 intensity}
//   [1200] u32 microseconds since the top of the hour
//   [1204] u8 return mode (0x37 strongest, 0x38 last, 0x39 dual; "reserved" before fw 2.2.20.0)
//   [1205] u8 product id (0x21 = HDL-32E)
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

namespace tnr::fw::hdl32e {

inline constexpr std::size_t kDataPacketSize = 1206;
inline constexpr std::uint16_t kDataPort = 2368;
inline constexpr int kBlocksPerPacket = 12;
inline constexpr int kLasersPerBlock = 32;
inline constexpr std::size_t kBlockSize = 100;
inline constexpr std::uint16_t kBlockFlag = 0xEEFF;
inline constexpr std::uint32_t kAzimuthUnitsPerTurn = 36000;  // 0.01 deg units
inline constexpr double kDistanceUnitM = 0.002;
inline constexpr double kFiringPeriodUs = 1.152;  // one laser firing
inline constexpr double kBlockPeriodUs = 46.08;   // 32 firings + 9.216 us recharge
inline constexpr double kPacketPeriodUs = kBlockPeriodUs * kBlocksPerPacket;  // 552.96 us
inline constexpr std::uint32_t kMicrosecondsPerHour = 3'600'000'000u;
inline constexpr std::uint8_t kProductIdHdl32e = 0x21;

enum class ReturnMode : std::uint8_t { Strongest = 0x37, Last = 0x38, Dual = 0x39 };

// True for the three return-mode bytes the HDL-32E sends.
constexpr bool is_known_return_mode(std::uint8_t b) noexcept { return b >= 0x37 && b <= 0x39; }
const char* to_string(ReturnMode m) noexcept;

struct Block {
  std::uint16_t flag = kBlockFlag;
  std::uint16_t azimuth = 0;  // as sent: 0..35999, real captures also hold 36000
  std::array<std::uint16_t, kLasersPerBlock> distance{};  // 2 mm units, 0 = no return
  std::array<std::uint8_t, kLasersPerBlock> intensity{};
};

struct DataPacket {
  std::array<Block, kBlocksPerPacket> blocks{};
  std::uint32_t timestamp_us = 0;  // since the top of the hour
  std::uint8_t return_mode = static_cast<std::uint8_t>(ReturnMode::Strongest);
  std::uint8_t product_id = kProductIdHdl32e;
};

enum class DataPacketStatus : std::uint8_t {
  Ok,
  WrongSize,     // not 1206 bytes
  BadBlockFlag,  // some block flag is not 0xEEFF (the packet is dropped whole)
};
const char* to_string(DataPacketStatus s) noexcept;

// Parses the wire bytes. On any status but Ok, `out` is unspecified.
DataPacketStatus parse_data_packet(std::span<const std::uint8_t> bytes, DataPacket& out) noexcept;

// Writes the wire bytes (the simulator and the tests use the same layout the driver reads).
void encode_data_packet(const DataPacket& packet, std::span<std::uint8_t, kDataPacketSize> out) noexcept;

}  // namespace tnr::fw::hdl32e
