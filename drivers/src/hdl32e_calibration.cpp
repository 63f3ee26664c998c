#include "tnr/drivers/hdl32e_calibration.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "tnr/firmware_iface/hdl32e_lasers.hpp"

namespace tnr::drivers {

Hdl32eCalibration Hdl32eCalibration::nominal() {
  Hdl32eCalibration c;
  for (std::size_t j = 0; j < c.lasers.size(); ++j) c.lasers[j].vertical_deg = fw::hdl32e::kNominalVerticalDeg[j];
  return c;
}

std::array<std::uint8_t, 32> Hdl32eCalibration::rings() const {
  std::array<std::uint8_t, 32> order{};
  std::iota(order.begin(), order.end(), std::uint8_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](std::uint8_t a, std::uint8_t b) { return lasers[a].vertical_deg < lasers[b].vertical_deg; });
  std::array<std::uint8_t, 32> ring{};
  for (std::size_t r = 0; r < order.size(); ++r) ring[order[r]] = static_cast<std::uint8_t>(r);
  return ring;
}

std::string Hdl32eCalibration::validate() const {
  for (std::size_t j = 0; j < lasers.size(); ++j) {
    const LaserCorrection& l = lasers[j];
    const std::string who = "laser " + std::to_string(j);
    if (!std::isfinite(l.vertical_deg) || std::abs(l.vertical_deg) >= 90.0)
      return who + ": vertical angle must be finite and within (-90, 90) deg";
    if (!std::isfinite(l.rotation_deg) || std::abs(l.rotation_deg) > 180.0)
      return who + ": rotation correction must be within [-180, 180] deg";
    if (!std::isfinite(l.distance_m) || std::abs(l.distance_m) > 5.0)
      return who + ": distance correction must be within [-5, 5] m";
  }
  return {};
}

}  // namespace tnr::drivers
