#include "tnr/localisation/taught_path.hpp"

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
  TrackCoordinates best;
  if (points_.size() < 2) return best;
  double best_d2 = std::numeric_limits<double>::infinity();
  const std::size_t last = points_.size() - 2;
  for (std::size_t i = 0; i <= last; ++i) {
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
