#include <gtest/gtest.h>

#include <cmath>

#include "tnr/drivers/hdl32e_calibration.hpp"

using tnr::drivers::Hdl32eCalibration;

TEST(Hdl32eCalibration, RingsSortLasersByElevation) {
  const auto rings = Hdl32eCalibration::nominal().rings();
  // ros-drivers' calibration.cc: ring = j/2 for even j (the lower bank), 16 + (j-1)/2 for odd j.
  for (int j = 0; j < 32; ++j) {
    const int expected = j % 2 == 0 ? j / 2 : 16 + (j - 1) / 2;
    EXPECT_EQ(rings[static_cast<std::size_t>(j)], expected) << "laser " << j;
  }
}

TEST(Hdl32eCalibration, NominalTableMatchesTheManualFormula) {
  const auto cal = Hdl32eCalibration::nominal();
  for (int j = 0; j < 32; ++j) {
    const double formula = j % 2 == 0 ? -30.67 + 1.333 * (j / 2) : -9.33 + 1.333 * ((j - 1) / 2);
    EXPECT_NEAR(cal.lasers[static_cast<std::size_t>(j)].vertical_deg, formula, 0.012) << "laser " << j;
  }
  EXPECT_TRUE(cal.validate().empty());
}

TEST(Hdl32eCalibration, ValidateRejectsImpossibleAngles) {
  auto cal = Hdl32eCalibration::nominal();
  cal.lasers[3].vertical_deg = 95;
  EXPECT_NE(cal.validate().find("laser 3"), std::string::npos);
  cal = Hdl32eCalibration::nominal();
  cal.lasers[4].distance_m = std::nan("");
  EXPECT_NE(cal.validate().find("laser 4"), std::string::npos);
}
