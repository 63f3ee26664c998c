#pragma once
// NMEA 0183 $GPRMC ("recommended minimum") as the HDL-32E forwards it from its GPS input:
//   $GPRMC,hhmmss[.ss],A|V,ddmm.mmmm,N|S,dddmm.mmmm,E|W,knots,course,ddmmyy,magvar,E|W[,mode]*CS
// Parsing is allocation-free and total: any byte sequence gives a status, never a crash.
#include <cstdint>
#include <string_view>

namespace tnr::fw::nmea {

struct Gprmc {
  int hour = 0, minute = 0;
  double second = 0;
  bool valid_fix = false;  // status 'A' (active) versus 'V' (void)
  double latitude_deg = 0, longitude_deg = 0;  // north and east positive
  double speed_m_s = 0;                         // from knots
  double course_deg = 0;                        // true course over ground
  int day = 0, month = 0, year = 0;             // year as 20yy
  double magnetic_variation_deg = 0;            // east positive
  bool has_position = false;                    // latitude/longitude fields were present
  double seconds_of_hour() const noexcept { return minute * 60.0 + second; }
};

enum class Status : std::uint8_t { Ok, NotGprmc, BadChecksum, MissingChecksum, Malformed };
const char* to_string(Status s) noexcept;

// XOR of the bytes between '$' and '*'.
std::uint8_t checksum(std::string_view body) noexcept;

Status parse_gprmc(std::string_view sentence, Gprmc& out) noexcept;

}  // namespace tnr::fw::nmea
