#pragma once
// The HDL-32E's 32 lasers as the manual's table gives them (M32 p13 = ros-drivers 32db.yaml):
// laser id j in firing order; even j: -30.67 + 1.333 (j/2) deg, odd j: -9.33 + 1.333 ((j-1)/2) deg.
// No per-laser rotation, distance or offset corrections (all zero in 32db.yaml and VeloView's
// HDL-32.xml); a unit's own calibration file overrides this table.
#include <array>

namespace tnr::fw::hdl32e {

inline constexpr std::array<double, 32> kNominalVerticalDeg = {
    -30.67, -9.33, -29.33, -8.00, -28.00, -6.67, -26.67, -5.33, -25.33, -4.00, -24.00,
    -2.67,  -22.67, -1.33, -21.33, 0.00,  -20.00, 1.33,  -18.67, 2.67,  -17.33, 4.00,
    -16.00, 5.33,  -14.67, 6.67,  -13.33, 8.00,  -12.00, 9.33,  -10.67, 10.67};

}  // namespace tnr::fw::hdl32e
