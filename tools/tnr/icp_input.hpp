#pragma once
// A node's local map as an ICP input: voxelised like every other ICP input (icp.yaml
// `input.voxel`; 0 or less: as the map stores it). Offline tools (prune, loopclose): allocates.
#include "tnr/localisation/voxel_grid.hpp"
#include "tnr/mapping/feature_cloud.hpp"

namespace tnr::tools {

inline mapping::FeatureCloud icp_input(mapping::FeatureCloud local_map, double voxel_m) {
  if (!(voxel_m > 0)) return local_map;
  mapping::FeatureCloud out(local_map.size());
  loc::VoxelGrid grid(local_map.size());
  grid.downsample(local_map, voxel_m, out);
  return out;
}

}  // namespace tnr::tools
