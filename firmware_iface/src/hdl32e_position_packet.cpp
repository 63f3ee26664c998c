#include "tnr/firmware_iface/hdl32e_position_packet.hpp"

#include <algorithm>
#include <cmath>

#include <cmath>
#include <numbers>

#include "tnr/firmware_iface/byte_order.hpp"

namespace tnr::fw::hdl32e {
namespace {
constexpr std::size_t kImuOffset = 14;
constexpr std::size_t kTimestampOffset = 198;
constexpr std::size_t kPpsOffset = 202;
}  // namespace

std::string_view PositionPacket::sentence() const noexcept {
  std::size_t n = 0;
  while (n < kNmeaMaxLength && nmea[n] != '\0') ++n;
  return {nmea.data(), n};
}

ImuReading to_si(const ImuRaw& raw) noexcept {
  constexpr double kDegToRad = std::numbers::pi / 180.0;
  ImuReading r;
  r.gyro_rad_s = raw.gyro * kGyroDegPerSecPerLsb * kDegToRad;
  r.temperature_c = raw.temperature * kTemperatureCPerLsb + kTemperatureOffsetC;
  r.accel_x_m_s2 = raw.accel_x * kAccelGPerLsb * kStandardGravity;
  r.accel_y_m_s2 = raw.accel_y * kAccelGPerLsb * kStandardGravity;
  return r;
}

PositionPacketStatus parse_position_packet(std::span<const std::uint8_t> bytes, PositionPacket& out) noexcept {
  if (bytes.size() != kPositionPacketSize) return PositionPacketStatus::WrongSize;
  const std::uint8_t* p = bytes.data();
  for (int u = 0; u < kImuUnits; ++u) {
    const std::uint8_t* f = p + kImuOffset + 8 * static_cast<std::size_t>(u);
    ImuRaw& imu = out.imu[static_cast<std::size_t>(u)];
    imu.gyro = sign_extend_12(load_le16(f));
    imu.temperature = sign_extend_12(load_le16(f + 2));
    imu.accel_x = sign_extend_12(load_le16(f + 4));
    imu.accel_y = sign_extend_12(load_le16(f + 6));
  }
  out.timestamp_us = load_le32(p + kTimestampOffset);
  out.pps_status = p[kPpsOffset];
  std::size_t n = 0;
  for (; n < kNmeaMaxLength; ++n) {
    const char c = static_cast<char>(p[kNmeaOffset + n]);
    if (c == '\0') break;
    out.nmea[n] = c;
  }
  out.nmea[n] = '\0';
  return PositionPacketStatus::Ok;
}

void encode_position_packet(const PositionPacket& packet,
                            std::span<std::uint8_t, kPositionPacketSize> out) noexcept {
  std::uint8_t* p = out.data();
  for (std::size_t i = 0; i < kPositionPacketSize; ++i) p[i] = 0;
  for (int u = 0; u < kImuUnits; ++u) {
    std::uint8_t* f = p + kImuOffset + 8 * static_cast<std::size_t>(u);
    const ImuRaw& imu = packet.imu[static_cast<std::size_t>(u)];
    store_le16(f, static_cast<std::uint16_t>(imu.gyro) & 0x0FFF);
    store_le16(f + 2, static_cast<std::uint16_t>(imu.temperature) & 0x0FFF);
    store_le16(f + 4, static_cast<std::uint16_t>(imu.accel_x) & 0x0FFF);
    store_le16(f + 6, static_cast<std::uint16_t>(imu.accel_y) & 0x0FFF);
  }
  store_le32(p + kTimestampOffset, packet.timestamp_us);
  p[kPpsOffset] = packet.pps_status;
  const std::string_view s = packet.sentence();
  for (std::size_t i = 0; i < s.size(); ++i) p[kNmeaOffset + i] = static_cast<std::uint8_t>(s[i]);
}

ImuVector specific_force(const PositionPacket& p) noexcept {
  const ImuReading u0 = to_si(p.imu[0]), u1 = to_si(p.imu[1]), u2 = to_si(p.imu[2]);
  return {0.5 * (u0.accel_y_m_s2 - u2.accel_x_m_s2), 0.5 * (u1.accel_y_m_s2 + u2.accel_y_m_s2),
          0.5 * (u0.accel_x_m_s2 + u1.accel_x_m_s2)};
}

ImuVector angular_rate(const PositionPacket& p) noexcept {
  return {to_si(p.imu[1]).gyro_rad_s, -to_si(p.imu[0]).gyro_rad_s, to_si(p.imu[2]).gyro_rad_s};
}

namespace {
std::int16_t counts(double value, double per_lsb) noexcept {
  const double c = std::round(value / per_lsb);
  return static_cast<std::int16_t>(std::clamp(c, -2048.0, 2047.0));  // 12-bit two's complement
}
}  // namespace

void set_imu(PositionPacket& p, const ImuVector& f, const ImuVector& w) noexcept {
  const double a = kAccelGPerLsb * kStandardGravity, g = kGyroDegPerSecPerLsb * std::numbers::pi / 180.0;
  p.imu[0].accel_x = counts(f.z, a), p.imu[0].accel_y = counts(f.x, a), p.imu[0].gyro = counts(-w.y, g);
  p.imu[1].accel_x = counts(f.z, a), p.imu[1].accel_y = counts(f.y, a), p.imu[1].gyro = counts(w.x, g);
  p.imu[2].accel_x = counts(-f.x, a), p.imu[2].accel_y = counts(f.y, a), p.imu[2].gyro = counts(w.z, g);
}

}  // namespace tnr::fw::hdl32e
