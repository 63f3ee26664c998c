#pragma once
// TI / Puma (BDC-RDK24-derived) motor controller protocol: the Husky A200's internal motor
// bus (docs/protocols.md 2.2; clearpath puma_motor_driver). 29-bit extended ids:
//   id = 0x02020000 | class | index << 6 | device   (type 2 = motor, manufacturer 2 = TI)
// A read is the same id with DLC 0; the reply carries the same id with data.
// Fixed point, little-endian: 8.8 = int16/256, 16.16 = int32/65536.
#include <cstdint>
#include <span>
#include <vector>

#include "tnr/firmware_iface/can_frame.hpp"

namespace tnr::fw::puma {

inline constexpr std::uint32_t kBase = 0x02020000u;

// API classes (bits 15..10) and the full ids of the messages used (device OR'ed in).
enum class Id : std::uint32_t {
  VoltageEnable = 0x02020000, VoltageSet = 0x02020080,
  SpeedEnable = 0x02020400, SpeedSet = 0x02020480, SpeedP = 0x020204C0, SpeedI = 0x02020500,
  SpeedD = 0x02020540, SpeedRef = 0x02020580,
  PositionRef = 0x02020D80,
  StatusVoltageOut = 0x02021400, StatusBusVoltage = 0x02021440, StatusCurrent = 0x02021480,
  StatusTemperature = 0x020214C0, StatusPosition = 0x02021500, StatusSpeed = 0x02021540,
  StatusFault = 0x020215C0, StatusPower = 0x02021600, StatusControlMode = 0x02021640,
  StatusOutVoltage = 0x02021680, StatusAnalog = 0x020217C0,
  ConfigEncoderLines = 0x02021C40,
};
enum class ControlMode : std::uint8_t { Voltage = 0, Current = 1, Speed = 2, Position = 3, VoltageComp = 4 };
// StatusFault bits.
inline constexpr std::uint8_t kFaultCurrent = 0x01, kFaultTemperature = 0x02, kFaultBusVoltage = 0x04,
                              kFaultGate = 0x08, kFaultComms = 0x10;

// SPD_REF / POS_REF values (LM_REF_QUAD_ENCODER, LM_REF_ENCODER).
inline constexpr std::uint8_t kRefQuadEncoder = 3, kRefEncoder = 0;

constexpr std::uint32_t make_id(Id id, std::uint8_t device) noexcept {
  return static_cast<std::uint32_t>(id) | (device & 0x3Fu);
}

// Fixed point helpers (saturating on encode).
std::int32_t to_16_16(double v) noexcept;
double from_16_16(std::int32_t raw) noexcept;
std::int16_t to_8_8(double v) noexcept;
double from_8_8(std::int16_t raw) noexcept;

// Motor RPM for a wheel speed and back: rpm = w * 60 * gear / 2 pi.
double wheel_rad_s_to_motor_rpm(double rad_s, double gear_ratio) noexcept;
double motor_rpm_to_wheel_rad_s(double rpm, double gear_ratio) noexcept;
// Encoder position (motor revolutions) to wheel radians: rad = rev * 2 pi / gear.
double motor_rev_to_wheel_rad(double rev, double gear_ratio) noexcept;

// The payload length of a write / reply with this id: u8 1, u16 2, 8.8 2, 16.16 4; 0 for the
// enables (VoltageEnable, SpeedEnable), which carry no data.
std::uint8_t payload_length(Id id) noexcept;

can::Frame encode_speed_set(std::uint8_t device, double motor_rpm) noexcept;
// DLC 0. For VoltageEnable / SpeedEnable this *is* the command (upstream "reads" SPD_EN to
// enter speed mode), so decode() reports it as ReadRequest and the firmware acts on it.
can::Frame encode_read_request(Id id, std::uint8_t device) noexcept;
can::Frame encode_u8(Id id, std::uint8_t device, std::uint8_t value) noexcept;
can::Frame encode_u16(Id id, std::uint8_t device, std::uint16_t value) noexcept;
can::Frame encode_16_16(Id id, std::uint8_t device, double value) noexcept;
can::Frame encode_8_8(Id id, std::uint8_t device, double value) noexcept;

struct StartupSettings {
  std::uint16_t encoder_lines = 1024;  // counts per revolution
  double p = 0.1, i = 0.01, d = 0.0;   // speed-loop gains (16.16)
};
// The configuration the host sends after power-up, in the order of puma driver.cpp's
// configuration states: clear the power flag (write 1 to StatusPower), position reference
// (encoder), speed reference (quadrature encoder), encoder lines, speed enable (closed loop),
// control mode = speed (again SpeedEnable: the API selects a mode by its enable message, and
// upstream sends it in both states), P, I, D. Nine frames. Each is then read back and
// compared (see the base driver).
std::vector<can::Frame> startup_sequence(std::uint8_t device, const StartupSettings& s);

enum class DecodeStatus : std::uint8_t { Ok, NotPuma, WrongLength, ReadRequest };

struct Decoded {
  Id id = Id::StatusSpeed;  // the message, device bits cleared
  std::uint8_t device = 0;
  double value = 0;          // fixed-point values decoded to double (rpm, rev, V, A, degC, duty)
  std::uint32_t integer = 0; // u8/u16 values (fault bits, power flag, mode, lines)
};

// NotPuma: not an extended data frame, or its id (device bits cleared) is not in `Id`.
// On WrongLength and ReadRequest, `id` and `device` are filled.
DecodeStatus decode(const can::Frame& frame, Decoded& out) noexcept;

}  // namespace tnr::fw::puma
