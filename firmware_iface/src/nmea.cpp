#include "tnr/firmware_iface/nmea.hpp"

#include <array>
#include <charconv>

namespace tnr::fw::nmea {
namespace {

constexpr double kKnotToMetresPerSecond = 1852.0 / 3600.0;
constexpr std::size_t kMaxFields = 16;

int hex_value(char c) noexcept {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return -1;
}

bool parse_double(std::string_view s, double& out) noexcept {
  if (s.empty()) return false;
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
  return ec == std::errc() && ptr == s.data() + s.size();
}

bool parse_digits(std::string_view s, int& out) noexcept {
  if (s.empty()) return false;
  int v = 0;
  for (char c : s) {
    if (c < '0' || c > '9') return false;
    v = v * 10 + (c - '0');
  }
  out = v;
  return true;
}

// ddmm.mmmm (latitude, 2 degree digits) or dddmm.mmmm (longitude, 3).
bool parse_angle(std::string_view s, int degree_digits, double& deg) noexcept {
  if (s.size() < static_cast<std::size_t>(degree_digits) + 2) return false;
  int d = 0;
  double m = 0;
  if (!parse_digits(s.substr(0, static_cast<std::size_t>(degree_digits)), d)) return false;
  if (!parse_double(s.substr(static_cast<std::size_t>(degree_digits)), m) || m < 0 || m >= 60) return false;
  deg = d + m / 60.0;
  return true;
}

}  // namespace

const char* to_string(Status s) noexcept {
  switch (s) {
    case Status::Ok: return "ok";
    case Status::NotGprmc: return "not a $GPRMC sentence";
    case Status::BadChecksum: return "checksum mismatch";
    case Status::MissingChecksum: return "no checksum";
    case Status::Malformed: return "malformed field";
  }
  return "unknown";
}

std::uint8_t checksum(std::string_view body) noexcept {
  std::uint8_t x = 0;
  for (char c : body) x ^= static_cast<std::uint8_t>(c);
  return x;
}

Status parse_gprmc(std::string_view s, Gprmc& out) noexcept {
  while (!s.empty() && (s.back() == '\r' || s.back() == '\n')) s.remove_suffix(1);
  if (s.substr(0, 7) != "$GPRMC,") return Status::NotGprmc;
  const std::size_t star = s.rfind('*');
  if (star == std::string_view::npos || star + 3 != s.size()) return Status::MissingChecksum;
  const int hi = hex_value(s[star + 1]), lo = hex_value(s[star + 2]);
  if (hi < 0 || lo < 0) return Status::MissingChecksum;
  if (checksum(s.substr(1, star - 1)) != static_cast<std::uint8_t>(hi * 16 + lo)) return Status::BadChecksum;

  std::array<std::string_view, kMaxFields> f{};
  std::size_t n = 0;
  std::string_view body = s.substr(7, star - 7);
  while (n < kMaxFields) {
    const std::size_t comma = body.find(',');
    f[n++] = body.substr(0, comma);
    if (comma == std::string_view::npos) break;
    body.remove_prefix(comma + 1);
  }
  if (n < 9) return Status::Malformed;

  Gprmc r;
  // 0 time hhmmss[.sss]
  if (f[0].size() < 6) return Status::Malformed;
  if (!parse_digits(f[0].substr(0, 2), r.hour) || !parse_digits(f[0].substr(2, 2), r.minute) ||
      !parse_double(f[0].substr(4), r.second) || r.hour > 23 || r.minute > 59 || r.second >= 61)
    return Status::Malformed;
  // 1 status
  if (f[1] != "A" && f[1] != "V") return Status::Malformed;
  r.valid_fix = f[1] == "A";
  // 2-5 latitude, N/S, longitude, E/W (empty without a fix)
  if (!f[2].empty() || !f[4].empty()) {
    if (!parse_angle(f[2], 2, r.latitude_deg) || !parse_angle(f[4], 3, r.longitude_deg)) return Status::Malformed;
    if (f[3] == "S") r.latitude_deg = -r.latitude_deg;
    else if (f[3] != "N") return Status::Malformed;
    if (f[5] == "W") r.longitude_deg = -r.longitude_deg;
    else if (f[5] != "E") return Status::Malformed;
    r.has_position = true;
  }
  // 6 speed (knots), 7 course
  if (!f[6].empty()) {
    double knots = 0;
    if (!parse_double(f[6], knots)) return Status::Malformed;
    r.speed_m_s = knots * kKnotToMetresPerSecond;
  }
  if (!f[7].empty() && !parse_double(f[7], r.course_deg)) return Status::Malformed;
  // 8 date ddmmyy
  if (f[8].size() != 6 || !parse_digits(f[8].substr(0, 2), r.day) || !parse_digits(f[8].substr(2, 2), r.month) ||
      !parse_digits(f[8].substr(4, 2), r.year) || r.day < 1 || r.day > 31 || r.month < 1 || r.month > 12)
    return Status::Malformed;
  r.year += 2000;
  // 9-10 magnetic variation, E/W (optional)
  if (n > 10 && !f[9].empty()) {
    if (!parse_double(f[9], r.magnetic_variation_deg)) return Status::Malformed;
    if (f[10] == "W") r.magnetic_variation_deg = -r.magnetic_variation_deg;
    else if (f[10] != "E") return Status::Malformed;
  }
  out = r;
  return Status::Ok;
}

}  // namespace tnr::fw::nmea
