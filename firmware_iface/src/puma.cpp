#include "tnr/firmware_iface/puma.hpp"

#include <array>
#include <cmath>
#include <limits>
#include <numbers>

#include "tnr/firmware_iface/byte_order.hpp"

namespace tnr::fw::puma {
namespace {

// How each message's payload is coded (puma_motor_driver registerSignal<T>: uint8_t -> u8,
// uint16_t -> u16, float -> 8.8, double -> 16.16).
enum class Coding : std::uint8_t { None, U8, U16, Fixed8_8, Fixed16_16 };

bool coding_of(std::uint32_t api, Coding& c) noexcept {
  switch (static_cast<Id>(api)) {
    case Id::VoltageEnable:
    case Id::SpeedEnable: c = Coding::None; return true;
    case Id::SpeedRef:
    case Id::PositionRef:
    case Id::StatusFault:
    case Id::StatusPower:
    case Id::StatusControlMode: c = Coding::U8; return true;
    case Id::ConfigEncoderLines: c = Coding::U16; return true;
    case Id::VoltageSet:
    case Id::StatusVoltageOut:
    case Id::StatusBusVoltage:
    case Id::StatusCurrent:
    case Id::StatusTemperature:
    case Id::StatusOutVoltage:
    case Id::StatusAnalog: c = Coding::Fixed8_8; return true;
    case Id::SpeedSet:
    case Id::SpeedP:
    case Id::SpeedI:
    case Id::SpeedD:
    case Id::StatusPosition:
    case Id::StatusSpeed: c = Coding::Fixed16_16; return true;
  }
  return false;  // an id value outside the enum
}

constexpr std::uint8_t length_of(Coding c) noexcept {
  switch (c) {
    case Coding::None: return 0;
    case Coding::U8: return 1;
    case Coding::U16:
    case Coding::Fixed8_8: return 2;
    case Coding::Fixed16_16: return 4;
  }
  return 0;
}

// Round to nearest and saturate; NaN encodes as 0 (a command must never become full scale).
template <typename Int>
Int saturate(double scaled) noexcept {
  if (std::isnan(scaled)) return 0;
  constexpr double lo = static_cast<double>(std::numeric_limits<Int>::min());
  constexpr double hi = static_cast<double>(std::numeric_limits<Int>::max());
  if (scaled <= lo) return std::numeric_limits<Int>::min();
  if (scaled >= hi) return std::numeric_limits<Int>::max();
  return static_cast<Int>(std::llround(scaled));
}

constexpr double kTwoPi = 2.0 * std::numbers::pi;

}  // namespace

std::int32_t to_16_16(double v) noexcept { return saturate<std::int32_t>(v * 65536.0); }
double from_16_16(std::int32_t raw) noexcept { return static_cast<double>(raw) / 65536.0; }
std::int16_t to_8_8(double v) noexcept { return saturate<std::int16_t>(v * 256.0); }
double from_8_8(std::int16_t raw) noexcept { return static_cast<double>(raw) / 256.0; }

double wheel_rad_s_to_motor_rpm(double rad_s, double gear_ratio) noexcept { return rad_s * 60.0 * gear_ratio / kTwoPi; }
double motor_rpm_to_wheel_rad_s(double rpm, double gear_ratio) noexcept { return rpm * kTwoPi / (60.0 * gear_ratio); }
double motor_rev_to_wheel_rad(double rev, double gear_ratio) noexcept { return rev * kTwoPi / gear_ratio; }

std::uint8_t payload_length(Id id) noexcept {
  Coding c{};
  return coding_of(static_cast<std::uint32_t>(id), c) ? length_of(c) : 0;
}

can::Frame encode_speed_set(std::uint8_t device, double motor_rpm) noexcept {
  return encode_16_16(Id::SpeedSet, device, motor_rpm);
}

can::Frame encode_read_request(Id id, std::uint8_t device) noexcept {
  return can::make_extended(make_id(id, device), {});
}

can::Frame encode_u8(Id id, std::uint8_t device, std::uint8_t value) noexcept {
  const std::array<std::uint8_t, 1> b{value};
  return can::make_extended(make_id(id, device), b);
}

can::Frame encode_u16(Id id, std::uint8_t device, std::uint16_t value) noexcept {
  std::array<std::uint8_t, 2> b{};
  store_le16(b.data(), value);
  return can::make_extended(make_id(id, device), b);
}

can::Frame encode_16_16(Id id, std::uint8_t device, double value) noexcept {
  std::array<std::uint8_t, 4> b{};
  store_le32(b.data(), static_cast<std::uint32_t>(to_16_16(value)));
  return can::make_extended(make_id(id, device), b);
}

can::Frame encode_8_8(Id id, std::uint8_t device, double value) noexcept {
  std::array<std::uint8_t, 2> b{};
  store_le16(b.data(), static_cast<std::uint16_t>(to_8_8(value)));
  return can::make_extended(make_id(id, device), b);
}

std::vector<can::Frame> startup_sequence(std::uint8_t device, const StartupSettings& s) {
  // Clearing the power flag is a write of 1 (docs/protocols.md 2.2: "host writes 1 and expects 0";
  // driver.cpp configureParams writes 1 while lastPower() == 1).
  return {
      encode_u8(Id::StatusPower, device, 1),
      encode_u8(Id::PositionRef, device, kRefEncoder),
      encode_u8(Id::SpeedRef, device, kRefQuadEncoder),
      encode_u16(Id::ConfigEncoderLines, device, s.encoder_lines),
      encode_read_request(Id::SpeedEnable, device),  // closed loop, so the encoder is read
      encode_read_request(Id::SpeedEnable, device),  // control mode = speed
      encode_16_16(Id::SpeedP, device, s.p),
      encode_16_16(Id::SpeedI, device, s.i),
      encode_16_16(Id::SpeedD, device, s.d),
  };
}

DecodeStatus decode(const can::Frame& frame, Decoded& out) noexcept {
  if (!frame.extended() || frame.remote() || frame.error()) return DecodeStatus::NotPuma;
  const std::uint32_t id = frame.id();
  const std::uint32_t api = id & ~0x3Fu;
  Coding coding{};
  if (!coding_of(api, coding)) return DecodeStatus::NotPuma;

  out = Decoded{};
  out.id = static_cast<Id>(api);
  out.device = static_cast<std::uint8_t>(id & 0x3Fu);
  if (frame.len == 0) return DecodeStatus::ReadRequest;
  if (frame.len != length_of(coding)) return DecodeStatus::WrongLength;

  const std::uint8_t* d = frame.data.data();
  switch (coding) {
    case Coding::None: break;  // unreachable: length 0 returned above
    case Coding::U8: out.integer = d[0]; break;
    case Coding::U16: out.integer = load_le16(d); break;
    case Coding::Fixed8_8: out.value = from_8_8(static_cast<std::int16_t>(load_le16(d))); break;
    case Coding::Fixed16_16: out.value = from_16_16(static_cast<std::int32_t>(load_le32(d))); break;
  }
  return DecodeStatus::Ok;
}

}  // namespace tnr::fw::puma
