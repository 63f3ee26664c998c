#pragma once
// Velodyne HDL-32E position (GPS/IMU) packet: the 512-byte UDP payload sent to port 8308.
// Layout (docs/protocols.md 1.5; HDL-32E User's Manual Fig. B2; ros-drivers gps_imu branch):
//   [14]  3 x {gyro, temperature, accel_x, accel_y}: u16 LE, low 12 bits two's complement
//   [198] u32 LE microseconds since the top of the hour
//   [202] u8 PPS status on newer firmware (0 absent, 1 synchronising, 2 locked, 3 error)
//   [206] NMEA sentence ($GPRMC, some firmware $GPGGA), NUL-terminated, at most 72 bytes here
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

namespace tnr::fw::hdl32e {

inline constexpr std::size_t kPositionPacketSize = 512;
inline constexpr std::uint16_t kPositionPort = 8308;
inline constexpr std::size_t kNmeaOffset = 206;
inline constexpr std::size_t kNmeaMaxLength = 72;  // bytes 206..277 in the manual's figure
inline constexpr int kImuUnits = 3;

// Scale factors from the HDL-32E manual (one LSB of each 12-bit field).
inline constexpr double kGyroDegPerSecPerLsb = 0.09766;
inline constexpr double kTemperatureCPerLsb = 0.1453;
inline constexpr double kTemperatureOffsetC = 25.0;
inline constexpr double kAccelGPerLsb = 0.001221;
inline constexpr double kStandardGravity = 9.80665;

struct ImuRaw {  // one of the three gyro/accelerometer units, signed 12-bit counts
  std::int16_t gyro = 0, temperature = 0, accel_x = 0, accel_y = 0;
};

struct PositionPacket {
  std::array<ImuRaw, kImuUnits> imu{};
  std::uint32_t timestamp_us = 0;
  std::uint8_t pps_status = 0;
  std::array<char, kNmeaMaxLength + 1> nmea{};  // always NUL-terminated
  std::string_view sentence() const noexcept;
};

// One unit's reading in SI units (rad/s, degrees Celsius, m/s^2), before any axis remapping:
// the three units sit on different axes inside the sensor; the manual gives the mounting.
struct ImuReading {
  double gyro_rad_s = 0, temperature_c = 0, accel_x_m_s2 = 0, accel_y_m_s2 = 0;
};
ImuReading to_si(const ImuRaw& raw) noexcept;

// The sensor's specific force (m/s^2: acceleration minus gravity, so +g on z at rest upright)
// and angular rate (rad/s), in its own frame, from the three units. Each accelerometer axis is
// sensed by two units and is their mean: z = (u0.x + u1.x) / 2, x = (u0.y - u2.x) / 2,
// y = (u1.y + u2.y) / 2; rates x = u1, y = -u0, z = u2. The mounting as Velodyne's position
// packet converters remap it, and as real captures confirm: a level HDL-32E reads ~+g on the
// x accelerometers of units 0 and 1 alike (docs/protocols.md 1.5).
struct ImuVector {
  double x = 0, y = 0, z = 0;
};
ImuVector specific_force(const PositionPacket& packet) noexcept;
ImuVector angular_rate(const PositionPacket& packet) noexcept;
// The inverse (the simulator's): the units' counts for a specific force and rate, rounded and
// clamped to 12 bits. Temperatures are left as they are.
void set_imu(PositionPacket& packet, const ImuVector& force_m_s2, const ImuVector& rate_rad_s) noexcept;

enum class PositionPacketStatus : std::uint8_t { Ok, WrongSize };
PositionPacketStatus parse_position_packet(std::span<const std::uint8_t> bytes, PositionPacket& out) noexcept;
void encode_position_packet(const PositionPacket& packet,
                            std::span<std::uint8_t, kPositionPacketSize> out) noexcept;

// Sign-extends the low 12 bits of a field (the top nibble carries no value).
constexpr std::int16_t sign_extend_12(std::uint16_t v) noexcept {
  const int x = v & 0x0FFF;
  return static_cast<std::int16_t>(x >= 0x800 ? x - 0x1000 : x);
}

}  // namespace tnr::fw::hdl32e
