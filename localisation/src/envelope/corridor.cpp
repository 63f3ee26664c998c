#include "tnr/localisation/envelope/corridor.hpp"

#include <algorithm>
#include <cmath>

namespace tnr::loc::envelope {

double success_probability(const Prediction& p, double threshold) noexcept {
  const double sd = std::sqrt(std::max(p.variance, 1e-18));
  return 0.5 * std::erfc((threshold - p.mean) / (sd * std::sqrt(2.0)));
}

Corridor corridor_from(std::span<const double> offsets_m, std::span<const double> p_success, double level) noexcept {
  Corridor c;
  const std::size_t n = std::min(offsets_m.size(), p_success.size());
  if (n == 0) return c;
  std::size_t mid = 0;
  for (std::size_t i = 1; i < n; ++i)
    if (std::abs(offsets_m[i]) < std::abs(offsets_m[mid])) mid = i;
  if (!(p_success[mid] >= level)) return c;
  c.on_path = true;
  std::size_t hi = mid, lo = mid;
  while (hi + 1 < n && p_success[hi + 1] >= level) ++hi;
  while (lo > 0 && p_success[lo - 1] >= level) --lo;
  c.left_m = std::max(0.0, offsets_m[hi]);
  c.right_m = std::max(0.0, -offsets_m[lo]);
  return c;
}

}  // namespace tnr::loc::envelope
