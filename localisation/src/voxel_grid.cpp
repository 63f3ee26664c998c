// Voxel-grid downsampling in fixed memory: a sort of (voxel, class) keys, then one centroid per run.
#include "tnr/localisation/voxel_grid.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "icp_internal.hpp"

namespace tnr::loc {

VoxelGrid::VoxelGrid(std::size_t capacity) : keys_(capacity), order_(capacity) {}

std::size_t VoxelGrid::downsample(const mapping::FeatureCloud& in, double voxel_m, mapping::FeatureCloud& out) noexcept {
  out.clear();
  if (!(voxel_m > 0)) return 0;
  const std::size_t n = std::min(in.size(), keys_.size());
  const auto pts = in.points();
  const auto cls = in.classes();
  const auto var = in.variances();
  const double inv = 1.0 / voxel_m;
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3f& p = pts[i];
    const std::uint64_t cell = detail::cell_key(static_cast<std::int64_t>(std::floor(p.x() * inv)),
                                                static_cast<std::int64_t>(std::floor(p.y() * inv)),
                                                static_cast<std::int64_t>(std::floor(p.z() * inv)));
    // 63 bits of cell, class in the low bits of a 3-bit field (6 classes fit).
    keys_[i] = (cell << 3) | (static_cast<std::uint64_t>(cls[i]) & 7u);
    order_[i] = static_cast<std::uint32_t>(i);
  }
  // Sort the indices by key; ties by index keep the result independent of the sort.
  std::sort(order_.begin(), order_.begin() + static_cast<std::ptrdiff_t>(n), [&](std::uint32_t a, std::uint32_t b) {
    return keys_[a] != keys_[b] ? keys_[a] < keys_[b] : a < b;
  });
  std::size_t written = 0;
  for (std::size_t s = 0; s < n;) {
    const std::uint64_t key = keys_[order_[s]];
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    double vsum = 0;
    std::size_t e = s;
    for (; e < n && keys_[order_[e]] == key; ++e) {
      sum += pts[order_[e]].cast<double>();
      vsum += var[order_[e]];
    }
    const double cnt = static_cast<double>(e - s);
    if (!out.push((sum / cnt).cast<float>(), cls[order_[s]], static_cast<float>(vsum / cnt))) break;
    ++written;
    s = e;
  }
  return written;
}

}  // namespace tnr::loc
