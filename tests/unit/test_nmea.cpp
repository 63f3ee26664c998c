#include <gtest/gtest.h>

#include <random>

#include "tnr/firmware_iface/nmea.hpp"

using tnr::fw::nmea::Gprmc;
using tnr::fw::nmea::parse_gprmc;
using tnr::fw::nmea::Status;

TEST(Nmea, ParsesTheMontereySentence) {
  Gprmc r;
  ASSERT_EQ(parse_gprmc("$GPRMC,220632,A,3707.8324,N,12139.2864,W,000.0,144.7,111212,013.8,E,D*09", r), Status::Ok);
  EXPECT_EQ(r.hour, 22);
  EXPECT_EQ(r.minute, 6);
  EXPECT_DOUBLE_EQ(r.second, 32.0);
  EXPECT_TRUE(r.valid_fix);
  EXPECT_NEAR(r.latitude_deg, 37.0 + 7.8324 / 60.0, 1e-12);
  EXPECT_NEAR(r.longitude_deg, -(121.0 + 39.2864 / 60.0), 1e-12);
  EXPECT_DOUBLE_EQ(r.speed_m_s, 0.0);
  EXPECT_DOUBLE_EQ(r.course_deg, 144.7);
  EXPECT_EQ(r.day, 11);
  EXPECT_EQ(r.month, 12);
  EXPECT_EQ(r.year, 2012);
  EXPECT_DOUBLE_EQ(r.magnetic_variation_deg, 13.8);
  EXPECT_DOUBLE_EQ(r.seconds_of_hour(), 6 * 60 + 32.0);
}

TEST(Nmea, ConvertsKnotsAndHemispheres) {
  Gprmc r;
  // checksum computed for this body
  std::string body = "GPRMC,214106.50,A,3342.1000,S,01823.5000,E,010.3,188.2,230715,013.8,W";
  char cs[4];
  std::snprintf(cs, sizeof cs, "%02X", tnr::fw::nmea::checksum(body));
  ASSERT_EQ(parse_gprmc("$" + body + "*" + cs + "\r\n", r), Status::Ok);
  EXPECT_DOUBLE_EQ(r.second, 6.5);
  EXPECT_LT(r.latitude_deg, 0);
  EXPECT_GT(r.longitude_deg, 0);
  EXPECT_NEAR(r.speed_m_s, 10.3 * 1852.0 / 3600.0, 1e-12);
  EXPECT_DOUBLE_EQ(r.magnetic_variation_deg, -13.8);
}

TEST(Nmea, RefusesBadInputWithAReason) {
  Gprmc r;
  EXPECT_EQ(parse_gprmc("$GPRMC,220632,A,3707.8324,N,12139.2864,W,000.0,144.7,111212,013.8,E,D*08", r),
            Status::BadChecksum);
  EXPECT_EQ(parse_gprmc("$GPRMC,220632,A,3707.8324,N,12139.2864,W,000.0,144.7,111212,013.8,E,D", r),
            Status::MissingChecksum);
  EXPECT_EQ(parse_gprmc("$GPGGA,220632,3707.8324,N,12139.2864,W,1,08,0.9,545.4,M,46.9,M,,*47", r), Status::NotGprmc);
  EXPECT_EQ(parse_gprmc("", r), Status::NotGprmc);
  const std::string bad_month = "GPRMC,220632,A,3707.8324,N,12139.2864,W,000.0,144.7,111312,013.8,E";
  char cs[4];
  std::snprintf(cs, sizeof cs, "%02X", tnr::fw::nmea::checksum(bad_month));
  EXPECT_EQ(parse_gprmc("$" + bad_month + "*" + cs, r), Status::Malformed);
}

TEST(Nmea, AVoidFixWithoutPositionIsValidSyntax) {
  const std::string body = "GPRMC,000012,V,,,,,,,010180,,";
  char cs[4];
  std::snprintf(cs, sizeof cs, "%02X", tnr::fw::nmea::checksum(body));
  Gprmc r;
  ASSERT_EQ(parse_gprmc("$" + body + "*" + cs, r), Status::Ok);
  EXPECT_FALSE(r.valid_fix);
  EXPECT_FALSE(r.has_position);
}

TEST(Nmea, RandomBytesNeverCrash) {
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> byte(0, 255), len(0, 90);
  const std::string prefix = "$GPRMC,";
  int ok = 0;
  for (int i = 0; i < 20000; ++i) {
    std::string s = i % 2 ? prefix : "";
    const int n = len(rng);
    for (int k = 0; k < n; ++k) s.push_back(static_cast<char>(i % 3 ? byte(rng) : "0123456789,.*AVNSEW"[byte(rng) % 19]));
    Gprmc r;
    ok += parse_gprmc(s, r) == Status::Ok;
  }
  EXPECT_LT(ok, 20000);  // a random line almost never passes the checksum and field checks
}
