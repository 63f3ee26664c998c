#include "hdl32e_position_sim.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <numbers>
#include <string_view>

#include "hdl32e_sim.hpp"
#include "tnr/firmware_iface/nmea.hpp"

namespace tnr::sim {
namespace {

namespace hdl = fw::hdl32e;

constexpr double kEarthRadiusM = 6'371'000.0;
constexpr double kKnotsPerMs = 3600.0 / 1852.0;
constexpr double kDiffStepS = 0.01;      // finite-difference half-window for velocity and rates
constexpr double kSensorTemperatureC = 40.0;  // a warm sensor head

std::int16_t to_counts(double value, double per_lsb) noexcept {
  const double c = std::round(value / per_lsb);
  return static_cast<std::int16_t>(std::clamp(c, -2048.0, 2047.0));  // 12-bit two's complement
}

struct Motion {
  Eigen::Vector3d velocity_world = Eigen::Vector3d::Zero();
  Eigen::Vector3d accel_world = Eigen::Vector3d::Zero();
  Eigen::Vector3d omega_lidar = Eigen::Vector3d::Zero();  // body rates
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
};

// Central differences, one-sided at the trajectory's ends (never queried outside it).
Motion motion_at(const SensorTrajectory& traj, double t) {
  const double ta = std::max(traj.start_s(), t - kDiffStepS);
  const double tb = std::min(traj.end_s(), t + kDiffStepS);
  Motion m;
  m.pose = traj.lidar_pose(t);
  if (!(tb > ta)) return m;
  const Eigen::Isometry3d pa = traj.lidar_pose(ta), pb = traj.lidar_pose(tb);
  m.velocity_world = (pb.translation() - pa.translation()) / (tb - ta);
  if (t > ta && tb > t) {
    const Eigen::Vector3d v1 = (m.pose.translation() - pa.translation()) / (t - ta);
    const Eigen::Vector3d v2 = (pb.translation() - m.pose.translation()) / (tb - t);
    m.accel_world = (v2 - v1) / (0.5 * (tb - ta));
  }
  const Eigen::AngleAxisd d(pa.linear().transpose() * pb.linear());  // in the lidar frame
  m.omega_lidar = d.axis() * (d.angle() / (tb - ta));
  return m;
}

// "ddmm.mmmm" / "dddmm.mmmm" and the hemisphere letter.
int format_angle(char* out, std::size_t size, double deg, int deg_digits, char pos, char neg) {
  const char hemi = deg >= 0 ? pos : neg;
  deg = std::abs(deg);
  int whole = static_cast<int>(deg);
  double minutes = (deg - whole) * 60.0;
  if (std::round(minutes * 1e4) >= 60.0 * 1e4) {  // 59.99995 would print as 60.0000
    ++whole;
    minutes = 0;
  }
  return std::snprintf(out, size, "%0*d%07.4f,%c", deg_digits, whole, minutes, hemi);
}

}  // namespace

UtcTime utc_from_epoch(std::int64_t epoch_s) noexcept {
  // Howard Hinnant's civil_from_days.
  std::int64_t days = epoch_s / 86400, sod = epoch_s % 86400;
  if (sod < 0) {
    sod += 86400;
    --days;
  }
  const std::int64_t z = days + 719468;
  const std::int64_t era = (z >= 0 ? z : z - 146096) / 146097;
  const std::int64_t doe = z - era * 146097;
  const std::int64_t yoe = (doe - doe / 1460 + doe / 36524 - doe / 146096) / 365;
  const std::int64_t doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
  const std::int64_t mp = (5 * doy + 2) / 153;
  UtcTime u;
  u.day = static_cast<int>(doy - (153 * mp + 2) / 5 + 1);
  u.month = static_cast<int>(mp < 10 ? mp + 3 : mp - 9);
  u.year = static_cast<int>(yoe + era * 400 + (u.month <= 2 ? 1 : 0));
  u.hour = static_cast<int>(sod / 3600);
  u.minute = static_cast<int>(sod / 60 % 60);
  u.second = static_cast<int>(sod % 60);
  return u;
}

hdl::PositionPacket simulate_position_packet(const SensorTrajectory& traj, double t_s, std::uint32_t timestamp_us,
                                             const LidarSimConfig& config) {
  hdl::PositionPacket p;
  p.timestamp_us = timestamp_us;
  p.pps_status = 2;  // locked: the simulated GPS always has its PPS

  // IMU. Specific force = acceleration minus gravity, in the lidar frame, written to the units
  // as the sensor mounts them (fw::hdl32e::set_imu).
  const Motion m = motion_at(traj, std::clamp(t_s, traj.start_s(), traj.end_s()));
  const Eigen::Vector3d f =
      m.pose.linear().transpose() * (m.accel_world + Eigen::Vector3d(0, 0, hdl::kStandardGravity));
  hdl::set_imu(p, {f.x(), f.y(), f.z()}, {m.omega_lidar.x(), m.omega_lidar.y(), m.omega_lidar.z()});
  for (auto& imu : p.imu) imu.temperature = to_counts(kSensorTemperatureC - hdl::kTemperatureOffsetC, hdl::kTemperatureCPerLsb);

  // GPS: the fix of the last whole second.
  const double fix_t = std::floor(t_s);
  const Motion g = motion_at(traj, std::clamp(fix_t, traj.start_s(), traj.end_s()));
  const Eigen::Vector3d xyz = g.pose.translation();
  const double lat0 = config.origin_latitude_deg;
  const double lat = lat0 + xyz.y() / kEarthRadiusM * (180.0 / std::numbers::pi);
  const double lon = config.origin_longitude_deg +
                     xyz.x() / (kEarthRadiusM * std::cos(lat0 * std::numbers::pi / 180.0)) * (180.0 / std::numbers::pi);
  const double vx = g.velocity_world.x(), vy = g.velocity_world.y();
  const double speed_knots = std::hypot(vx, vy) * kKnotsPerMs;
  double course = std::atan2(vx, vy) * (180.0 / std::numbers::pi);  // from north, clockwise
  if (course < 0) course += 360.0;
  if (std::round(course * 10) >= 3600) course = 0;
  const UtcTime u = utc_from_epoch(static_cast<std::int64_t>(fix_t));

  char lat_s[20], lon_s[20], body[96];
  format_angle(lat_s, sizeof lat_s, lat, 2, 'N', 'S');
  format_angle(lon_s, sizeof lon_s, lon, 3, 'E', 'W');
  const int n = std::snprintf(body, sizeof body, "GPRMC,%02d%02d%02d,A,%s,%s,%.1f,%.1f,%02d%02d%02d,,,A", u.hour,
                              u.minute, u.second, lat_s, lon_s, speed_knots, course, u.day, u.month, u.year % 100);
  const std::string_view bv(body, static_cast<std::size_t>(std::max(n, 0)));
  // '$' + body + "*CS" + CRLF; the CRLF is left off if the field would overflow.
  char sentence[128];
  int len = std::snprintf(sentence, sizeof sentence, "$%s*%02X\r\n", body, fw::nmea::checksum(bv));
  if (len > static_cast<int>(hdl::kNmeaMaxLength)) len -= 2;
  len = std::clamp(len, 0, static_cast<int>(hdl::kNmeaMaxLength));
  std::memcpy(p.nmea.data(), sentence, static_cast<std::size_t>(len));
  p.nmea[static_cast<std::size_t>(len)] = '\0';
  return p;
}

}  // namespace tnr::sim
