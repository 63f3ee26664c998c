#pragma once
// The voxel grid as tnr computed it until 2026-12-18: every point's index sorted by its
// (cell << 3 | class) key, ties by index, one centroid per run of equal keys. Kept as the
// reference the hash-based loc::VoxelGrid must equal to the bit (tests/unit/test_voxel_grid.cpp)
// and as its peer in bench_icp.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <vector>

#include "tnr/mapping/feature_cloud.hpp"

namespace tnr::test {

class SortedVoxelGrid {
 public:
  explicit SortedVoxelGrid(std::size_t capacity) : keys_(capacity), order_(capacity) {}

  std::size_t downsample(const mapping::FeatureCloud& in, double voxel_m, mapping::FeatureCloud& out) {
    out.clear();
    if (!(voxel_m > 0)) return 0;
    const std::size_t n = std::min(in.size(), keys_.size());
    const auto pts = in.points();
    const auto cell = [&](float v) {
      const auto k = static_cast<std::int64_t>(std::floor(v * (1.0 / voxel_m))) + (1 << 20);
      return static_cast<std::uint64_t>(std::clamp<std::int64_t>(k, 0, (1 << 21) - 1));
    };
    for (std::size_t i = 0; i < n; ++i) {
      const std::uint64_t c = (cell(pts[i].x()) << 42) | (cell(pts[i].y()) << 21) | cell(pts[i].z());
      keys_[i] = (c << 3) | (static_cast<std::uint64_t>(in.classes()[i]) & 7u);
    }
    std::iota(order_.begin(), order_.begin() + static_cast<std::ptrdiff_t>(n), 0u);
    std::sort(order_.begin(), order_.begin() + static_cast<std::ptrdiff_t>(n), [&](std::uint32_t a, std::uint32_t b) {
      return keys_[a] != keys_[b] ? keys_[a] < keys_[b] : a < b;
    });
    std::size_t written = 0;
    for (std::size_t s = 0; s < n;) {
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      double vsum = 0;
      std::size_t e = s;
      for (; e < n && keys_[order_[e]] == keys_[order_[s]]; ++e) {
        sum += pts[order_[e]].cast<double>();
        vsum += in.variances()[order_[e]];
      }
      const double cnt = static_cast<double>(e - s);
      if (!out.push((sum / cnt).cast<float>(), in.classes()[order_[s]], static_cast<float>(vsum / cnt))) break;
      ++written;
      s = e;
    }
    return written;
  }

 private:
  std::vector<std::uint64_t> keys_;
  std::vector<std::uint32_t> order_;
};

}  // namespace tnr::test
