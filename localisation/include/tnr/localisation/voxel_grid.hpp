#pragma once
// Voxel-grid downsampling in fixed memory: one point per occupied (voxel, class), the centroid
// of the points that fell in it, their class, their mean height variance, written in (voxel,
// class) key order. The capacity is set at construction; downsample() never allocates.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "tnr/mapping/feature_cloud.hpp"

namespace tnr::loc {

class VoxelGrid {
 public:
  explicit VoxelGrid(std::size_t capacity);
  // Writes into `out` (cleared first); returns the number of voxels written (out's capacity
  // bounds it: the lowest keys are kept). Points beyond this grid's capacity are ignored.
  // Voxel size > 0.
  std::size_t downsample(const mapping::FeatureCloud& in, double voxel_m, mapping::FeatureCloud& out) noexcept;

 private:
  // One occupied (voxel, class): sums in the points' input order, so the centroid is the same
  // double sum a sort of the points by key would add up.
  struct Voxel {
    std::uint64_t key;  // voxel key << 3 | class
    double x, y, z, variance;
    std::uint32_t count;
    std::uint32_t slot;  // its place in slots_, cleared after the call
  };
  std::uint32_t find_or_add(std::uint64_t key, std::size_t& voxels) noexcept;

  std::vector<std::uint32_t> slots_;  // open addressing (linear probing) into voxels_; kEmpty
  std::vector<Voxel> voxels_;
  std::vector<std::uint32_t> order_;  // voxels_ sorted by key
};

}  // namespace tnr::loc
