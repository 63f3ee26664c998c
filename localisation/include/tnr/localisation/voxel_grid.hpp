#pragma once
// Voxel-grid downsampling in fixed memory (sort-based): one point per occupied (voxel, class),
// the centroid of the points that fell in it, their class, their mean height variance. The
// capacity is set at construction; downsample() never allocates.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "tnr/mapping/feature_cloud.hpp"

namespace tnr::loc {

class VoxelGrid {
 public:
  explicit VoxelGrid(std::size_t capacity);
  // Writes into `out` (cleared first); returns the number of voxels written (out's capacity
  // bounds it). Points beyond this grid's capacity are ignored. Voxel size > 0.
  std::size_t downsample(const mapping::FeatureCloud& in, double voxel_m, mapping::FeatureCloud& out) noexcept;

 private:
  std::vector<std::uint64_t> keys_;  // (voxel key << 3 | class) sorted with the index below
  std::vector<std::uint32_t> order_;
};

}  // namespace tnr::loc
