#pragma once
// Clearpath Lynx BLDC motor controllers: the CAN protocol of the Husky A300's four drive
// controllers (docs/protocols.md 2.3; clearpath_robot lynx_motor_driver). 29-bit extended ids,
// id = (message << 7) | node. Values travel in each controller's own sense:
// wheel rad/s (forward positive) = value x the node's direction.
#include <array>
#include <cstdint>
#include <optional>

#include "tnr/firmware_iface/can_frame.hpp"

namespace tnr::fw::lynx {

enum class Message : std::uint16_t {
  VelocityDemand = 0x606B,    // host -> node: float32 rad/s, DLC 4
  Feedback = 0x7000,          // node -> host: [u8 index][f32], DLC 5, 50 Hz
  Status = 0x7001,            // node -> host: [u8 index][f32 or u32], DLC 5, 20 Hz
  Debug = 0x7002,             // node -> host
  SystemProtection = 0xC000,  // host -> node: u8 state, every 1 s
  MotorProtection = 0xC001,   // node -> host: u8 state
};

enum class FeedbackIndex : std::uint8_t { Current = 0, Voltage = 1, Velocity = 2, Travel = 3 };
enum class StatusIndex : std::uint8_t {
  Version = 0, MotorTemperature = 1, McuTemperature = 2, PcbTemperature = 3,
  StatusFlags = 4, WarningFlags = 5, ErrorFlags = 6,
};
// Status indices 0 and 4..6 carry a u32; the others a float32.
constexpr bool status_is_integer(StatusIndex i) noexcept {
  return i == StatusIndex::Version || i == StatusIndex::StatusFlags || i == StatusIndex::WarningFlags ||
         i == StatusIndex::ErrorFlags;
}

// Status flag bits (status index 4), shared by the driver and the firmware model. docs/protocols.md
// 2.3 lists the index but not the bits; these are clearpath_motor_msgs LynxStatus.msg
// (STATUS_FLAG_* are bit numbers: ADC_CALIBRATED 0, FOC_ENABLED 1, CALIBRATION_REQUESTED 2,
// CALIBRATION_CANCELLED 3, ESTOPPED 4), and lynx_motor_driver.cpp sets
// `stopped = status_flags & (1 << STATUS_FLAG_ESTOPPED)`. So the e-stop is bit 4, not bit 0:
// bit 0 (ADC calibrated) is set on a healthy node. Still to be confirmed on hardware.
inline constexpr std::uint32_t kStatusFlagAdcCalibrated = 1u << 0;
inline constexpr std::uint32_t kStatusFlagFocEnabled = 1u << 1;
inline constexpr std::uint32_t kStatusFlagCalibrationRequested = 1u << 2;
inline constexpr std::uint32_t kStatusFlagCalibrationCancelled = 1u << 3;
inline constexpr std::uint32_t kStatusFlagEstop = 1u << 4;  // hardware stop engaged
// Error flag bit 0 (LynxStatus.msg ERROR_FLAG_NOT_CALIBRATED); other error bits are reported
// as a raw mask.
inline constexpr std::uint32_t kErrorFlagNotCalibrated = 1u << 0;

// The system protection states the host broadcasts (0 normal; higher values restrict the
// controllers). The values follow clearpath's SystemProtection message.
enum class ProtectionState : std::uint8_t { Normal = 0, Warning = 1, Throttled = 2, Limited = 3, Off = 4 };

// The A300's controllers (clearpath_robot config/a300.yaml).
struct Node {
  std::uint8_t id;
  int direction;  // +1 or -1: wheel forward = value x direction
};
inline constexpr std::array<Node, 4> kA300Nodes = {{{101, +1}, {102, +1}, {103, -1}, {104, -1}}};  // RL FL FR RR

constexpr std::uint32_t make_id(Message m, std::uint8_t node) noexcept {
  return (static_cast<std::uint32_t>(m) << 7) | (node & 0x7Fu);
}

can::Frame encode_velocity_demand(std::uint8_t node, float rad_s) noexcept;
can::Frame encode_system_protection(std::uint8_t node, ProtectionState state) noexcept;
// Node -> host messages, as the firmware model sends them.
can::Frame encode_feedback(std::uint8_t node, FeedbackIndex index, float value) noexcept;
can::Frame encode_status_float(std::uint8_t node, StatusIndex index, float value) noexcept;
can::Frame encode_status_integer(std::uint8_t node, StatusIndex index, std::uint32_t value) noexcept;
can::Frame encode_motor_protection(std::uint8_t node, std::uint8_t state) noexcept;

// What one frame says.
enum class DecodeStatus : std::uint8_t {
  Ok,
  NotLynx,       // not an extended data frame of a Lynx message: ignore it
  WrongLength,   // a Lynx message with the wrong DLC: count and drop
  UnknownIndex,  // a feedback/status index this driver does not know: count and drop
};

struct Decoded {
  Message message = Message::Feedback;
  std::uint8_t node = 0;
  std::uint8_t index = 0;
  float value = 0;            // feedback, float status, velocity demand
  std::uint32_t integer = 0;  // integer status, protection states
};

// On WrongLength and UnknownIndex, `message` and `node` (and `index`) are filled so the caller
// can count per node. Debug frames decode with any index: `integer` holds the raw 32 bits and
// `value` the same bits read as a float (their meaning depends on the index).
DecodeStatus decode(const can::Frame& frame, Decoded& out) noexcept;

}  // namespace tnr::fw::lynx
