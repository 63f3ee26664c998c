#include "runtime/scan_ground.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace tnr::runtime {

ScanGround::ScanGround(double x_max_m, double y_half_m)
    : nx_(static_cast<int>(std::ceil(std::max(x_max_m, 0.1) / kBinM)) + 1),
      ny_(2 * (static_cast<int>(std::ceil(std::max(y_half_m, 0.1) / kBinM)) + 1)),
      y_half_(static_cast<float>(ny_ / 2) * kBinM),
      lowest_(static_cast<std::size_t>(nx_) * static_cast<std::size_t>(ny_), std::numeric_limits<float>::infinity()) {}

void ScanGround::clear() noexcept { std::fill(lowest_.begin(), lowest_.end(), std::numeric_limits<float>::infinity()); }

bool ScanGround::bin_of(float x, float y, int& ix, int& iy) const noexcept {
  if (!(x >= 0.0f) || !(std::abs(y) < y_half_)) return false;
  ix = static_cast<int>(x / kBinM);
  iy = static_cast<int>((y + y_half_) / kBinM);
  return ix < nx_ && iy >= 0 && iy < ny_;
}

void ScanGround::add(const Eigen::Vector3f& b) noexcept {
  int ix = 0, iy = 0;
  if (!bin_of(b.x(), b.y(), ix, iy)) return;
  float& low = lowest_[static_cast<std::size_t>(ix) * static_cast<std::size_t>(ny_) + static_cast<std::size_t>(iy)];
  low = std::min(low, b.z());
}

std::optional<float> ScanGround::lowest_near(const Eigen::Vector3f& b, double radius_m) const noexcept {
  int cx = 0, cy = 0;
  if (!bin_of(b.x(), b.y(), cx, cy)) return std::nullopt;
  // In bins; the epsilon keeps 0.3 / 0.1 = 2.9999... from losing the outer ring.
  const double r_bins = radius_m / kBinM + 1e-6;
  const int n = static_cast<int>(std::floor(r_bins));
  float low = std::numeric_limits<float>::infinity();
  for (int ix = std::max(cx - n, 0); ix <= std::min(cx + n, nx_ - 1); ++ix)
    for (int iy = std::max(cy - n, 0); iy <= std::min(cy + n, ny_ - 1); ++iy) {
      if ((ix - cx) * (ix - cx) + (iy - cy) * (iy - cy) > r_bins * r_bins) continue;
      low = std::min(low, lowest_[static_cast<std::size_t>(ix) * static_cast<std::size_t>(ny_) + static_cast<std::size_t>(iy)]);
    }
  if (std::isinf(low)) return std::nullopt;
  return low;
}

}  // namespace tnr::runtime
