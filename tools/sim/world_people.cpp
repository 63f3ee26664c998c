// Where a walking person is at a time.
#include "world_people.hpp"

#include <cmath>

namespace tnr::sim {

double Person::path_length() const noexcept {
  double len = 0;
  for (int i = 0; i + 1 < corner_count; ++i) len += (corners[i + 1] - corners[i]).norm();
  if (loop) return len + (corners[0] - corners[corner_count - 1]).norm();
  return 2 * len;
}

Eigen::Vector2d Person::position(double t_s) const noexcept {
  const double cycle = path_length();
  if (!(cycle > 0)) return corners[0];
  // fmod of a large record-clock time keeps ~1e-7 m precision: ample for a walker.
  double s = std::fmod(speed * t_s + phase, cycle);
  if (s < 0) s += cycle;
  const int legs = loop ? corner_count : corner_count - 1;
  // A non-loop walks the legs forward, then the same legs backward.
  const bool back = !loop && s > 0.5 * cycle;
  if (back) s = cycle - s;
  for (int i = 0; i < legs; ++i) {
    const Eigen::Vector2d& a = corners[i];
    const Eigen::Vector2d& b = corners[(i + 1) % corner_count];
    const double len = (b - a).norm();
    if (s <= len || i + 1 == legs) return len > 0 ? Eigen::Vector2d(a + (b - a) * std::min(s / len, 1.0)) : a;
    s -= len;
  }
  return corners[0];
}

}  // namespace tnr::sim
