#include "tnr/localisation/taught_path.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace tnr::loc {

TaughtPath::TaughtPath(const std::vector<Eigen::Vector2d>& points) {
  for (const Eigen::Vector2d& p : points)
    if (points_.empty() || (p - points_.back()).norm() > 1e-3) points_.push_back(p);
  cumulative_.assign(points_.size(), 0.0);
  for (std::size_t i = 1; i < points_.size(); ++i)
    cumulative_[i] = cumulative_[i - 1] + (points_[i] - points_[i - 1]).norm();
}

TrackCoordinates TaughtPath::locate(const Eigen::Vector2d& p) const noexcept {
  if (points_.size() < 2) return {};
  return locate_in(p, 0, points_.size() - 2);
}

TrackCoordinates TaughtPath::locate_near(const Eigen::Vector2d& p, double near, double window) const noexcept {
  if (points_.size() < 2) return {};
  // Segments [first, last] overlap [near - window, near + window] (cumulative_ is sorted).
  const auto lo = std::upper_bound(cumulative_.begin(), cumulative_.end(), near - window);
  const auto hi = std::lower_bound(cumulative_.begin(), cumulative_.end(), near + window);
  const std::size_t n_seg = points_.size() - 1;
  std::size_t first = lo == cumulative_.begin() ? 0 : static_cast<std::size_t>(lo - cumulative_.begin()) - 1;
  std::size_t last = static_cast<std::size_t>(hi - cumulative_.begin());
  first = std::min(first, n_seg - 1);
  last = std::clamp(last, first + 1, n_seg) - 1;
  return locate_in(p, first, last);
}

TrackCoordinates TaughtPath::locate_in(const Eigen::Vector2d& p, std::size_t first, std::size_t last_seg) const noexcept {
  TrackCoordinates best;
  double best_d2 = std::numeric_limits<double>::infinity();
  const std::size_t last = points_.size() - 2;
  for (std::size_t i = first; i <= last_seg; ++i) {
    const Eigen::Vector2d a = points_[i], d = points_[i + 1] - points_[i];
    const double len2 = d.squaredNorm();
    double f = (p - a).dot(d) / len2;
    // Only the end segments extend beyond their ends, so a robot past the path's end still
    // gets a lateral offset from the last direction of travel.
    if (i > 0) f = std::max(f, 0.0);
    if (i < last) f = std::min(f, 1.0);
    const Eigen::Vector2d foot = a + f * d;
    const double d2 = (p - foot).squaredNorm();
    if (d2 < best_d2) {
      best_d2 = d2;
      const double len = std::sqrt(len2);
      const double cross = (d.x() * (p.y() - a.y()) - d.y() * (p.x() - a.x())) / len;  // z of d x (p - a)
      best.cross_track = cross;
      best.along_track = cumulative_[i] + f * len;
      best.segment = i;
    }
  }
  return best;
}

}  // namespace tnr::loc
