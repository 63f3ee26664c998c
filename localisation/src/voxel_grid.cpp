// Voxel-grid downsampling in fixed memory: a hash of (voxel, class) keys accumulates the points
// in one pass, then only the occupied voxels are sorted. (It sorted every point by its key
// until 2026-12-18: a quarter of a repeat scan's time, docs/BENCHMARKS.md; the output is the
// same to the bit, tests/unit/test_voxel_grid.cpp.)
#include "tnr/localisation/voxel_grid.hpp"

#include <algorithm>
#include <bit>
#include <cmath>

#include "icp_internal.hpp"

namespace tnr::loc {
namespace {
constexpr std::uint32_t kEmpty = 0xffffffffu;
}

// At most half full: a probe ends after ~1.5 slots on average.
VoxelGrid::VoxelGrid(std::size_t capacity)
    : slots_(std::bit_ceil(std::max<std::size_t>(2 * capacity, 16)), kEmpty), voxels_(capacity), order_(capacity) {}

std::uint32_t VoxelGrid::find_or_add(std::uint64_t key, std::size_t& voxels) noexcept {
  const std::size_t mask = slots_.size() - 1;
  for (std::size_t s = detail::hash64(key) & mask;; s = (s + 1) & mask) {
    const std::uint32_t v = slots_[s];
    if (v == kEmpty) {
      const auto added = static_cast<std::uint32_t>(voxels++);
      slots_[s] = added;
      voxels_[added] = Voxel{key, 0, 0, 0, 0, 0, static_cast<std::uint32_t>(s)};
      return added;
    }
    if (voxels_[v].key == key) return v;
  }
}

std::size_t VoxelGrid::downsample(const mapping::FeatureCloud& in, double voxel_m, mapping::FeatureCloud& out) noexcept {
  out.clear();
  if (!(voxel_m > 0)) return 0;
  const std::size_t n = std::min(in.size(), voxels_.size());
  const auto pts = in.points();
  const auto cls = in.classes();
  const auto var = in.variances();
  const double inv = 1.0 / voxel_m;
  std::size_t m = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3f& p = pts[i];
    const std::uint64_t cell = detail::cell_key(static_cast<std::int64_t>(std::floor(p.x() * inv)),
                                                static_cast<std::int64_t>(std::floor(p.y() * inv)),
                                                static_cast<std::int64_t>(std::floor(p.z() * inv)));
    // 63 bits of cell, class in the low bits of a 3-bit field (6 classes fit).
    Voxel& v = voxels_[find_or_add((cell << 3) | (static_cast<std::uint64_t>(cls[i]) & 7u), m)];
    v.x += static_cast<double>(p.x());
    v.y += static_cast<double>(p.y());
    v.z += static_cast<double>(p.z());
    v.variance += static_cast<double>(var[i]);
    ++v.count;
  }
  for (std::size_t k = 0; k < m; ++k) order_[k] = static_cast<std::uint32_t>(k);
  std::sort(order_.begin(), order_.begin() + static_cast<std::ptrdiff_t>(m),
            [&](std::uint32_t a, std::uint32_t b) { return voxels_[a].key < voxels_[b].key; });
  std::size_t written = 0;
  for (std::size_t k = 0; k < m; ++k) {
    const Voxel& v = voxels_[order_[k]];
    const double cnt = static_cast<double>(v.count);
    const Eigen::Vector3d centroid = Eigen::Vector3d(v.x, v.y, v.z) / cnt;
    if (!out.push(centroid.cast<float>(), static_cast<mapping::PointClass>(v.key & 7u),
                  static_cast<float>(v.variance / cnt)))
      break;
    ++written;
  }
  for (std::size_t k = 0; k < m; ++k) slots_[voxels_[k].slot] = kEmpty;
  return written;
}

}  // namespace tnr::loc
