// What the ICP gets from the map (seed 002, Sec. 4): class-tagged points, about 1,000 per class
// chosen at random, and the class of each raw point of a scan.
#include <cmath>

#include "elevation_map_impl.hpp"

namespace tnr::mapping {

namespace {
// splitmix64: small, fast, and the same sequence on every platform for a given seed.
struct SplitMix64 {
  std::uint64_t state;
  std::uint64_t next() noexcept {
    std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  // Uniform in [0, bound) (bound small: the modulo bias is below 1e-12).
  std::uint64_t below(std::uint64_t bound) noexcept { return next() % bound; }
};
}  // namespace

Eigen::Vector3f ElevationMap::Impl::feature_of(std::size_t slot) const noexcept {
  const detail::Cell& c = cells[slot];
  const detail::GridIndex::SlotPos p = grid.position(slot);
  const double x = grid.centre_of(grid.lattice_i(p));
  const double y = grid.centre_of(grid.lattice_j(p));
  float z = c.height;
  // A vertical structure's fused height depends on the view point; its lowest point does not
  // (seed 002: d_v compares the lowest points). A gap cell's distinctive structure is the
  // underside of what overhangs the passage.
  if (c.cls == PointClass::Vertical) z = min_z_of(slot);
  else if (c.cls == PointClass::Gap) z = overhang_of(slot);
  return {static_cast<float>(x), static_cast<float>(y), z};
}

std::size_t ElevationMap::extract_features(FeatureCloud& out, std::uint64_t seed) const noexcept {
  const Impl& m = *impl_;
  const auto K = static_cast<std::size_t>(m.config.features_per_class);
  std::array<std::size_t, kPointClassCount> seen{};
  SplitMix64 rng{seed};
  // Reservoir sampling (Algorithm R) per class over the cells in row-major map order: a
  // uniform random subset of K cells, the same for the same seed and map, in one pass and no
  // allocation. Classes with fewer than K cells give all of them.
  const int n = m.grid.n;
  for (int row = 0; row < n; ++row) {
    const std::size_t base = static_cast<std::size_t>(detail::GridIndex::wrap(m.grid.min_j + row, n)) * static_cast<std::size_t>(n);
    for (int col = 0; col < n; ++col) {
      const std::size_t slot = base + static_cast<std::size_t>(detail::GridIndex::wrap(m.grid.min_i + col, n));
      const detail::Cell& c = m.cells[slot];
      if (c.count == 0 || c.cls == PointClass::Unknown) continue;
      const std::size_t k = index_of(c.cls);
      std::uint32_t* res = m.reservoir.data() + k * K;
      const std::size_t s = seen[k]++;
      if (s < K) {
        res[s] = static_cast<std::uint32_t>(slot);
      } else {
        const std::uint64_t r = rng.below(s + 1);
        if (r < K) res[r] = static_cast<std::uint32_t>(slot);
      }
    }
  }
  std::size_t written = 0;
  for (std::size_t k = 1; k < kPointClassCount; ++k) {
    const std::size_t take = seen[k] < K ? seen[k] : K;
    const std::uint32_t* res = m.reservoir.data() + k * K;
    for (std::size_t q = 0; q < take; ++q) {
      const detail::Cell& c = m.cells[res[q]];
      if (!out.push(m.feature_of(res[q]), c.cls, c.variance)) return written;
      ++written;
    }
  }
  return written;
}

std::size_t ElevationMap::label_points(std::span<const Eigen::Vector3f> points_sensor,
                                       const Eigen::Isometry3d& T_map_sensor, FeatureCloud& out) const noexcept {
  const Impl& m = *impl_;
  const Eigen::Matrix3f R = T_map_sensor.linear().cast<float>();
  const Eigen::Vector3f t = T_map_sensor.translation().cast<float>();
  std::size_t written = 0;
  for (const Eigen::Vector3f& p : points_sensor) {
    PointClass cls = PointClass::Unknown;
    float variance = 0;
    if (p.allFinite()) {
      const Eigen::Vector3f q = R * p + t;
      const std::int64_t i = m.grid.lattice(q.x()), j = m.grid.lattice(q.y());
      if (m.grid.inside(i, j)) {
        const detail::Cell& c = m.cells[m.grid.storage(i, j)];
        if (c.count > 0) {
          cls = c.cls;
          variance = c.variance;
        }
      }
    }
    if (!out.push(p, cls, variance)) break;
    ++written;
  }
  return written;
}

}  // namespace tnr::mapping
