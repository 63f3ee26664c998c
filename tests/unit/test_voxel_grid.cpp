// VoxelGrid: one centroid per (voxel, class), in key order, the same to the bit as sorting every
// point by its key (the implementation until 2026-12-18, kept here as the reference).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>

#include "alloc_counter.hpp"
#include "icp_test_data.hpp"
#include "tnr/localisation/voxel_grid.hpp"
#include "voxel_grid_reference.hpp"

namespace tnr {
namespace {

using mapping::FeatureCloud;
using mapping::PointClass;

FeatureCloud sorted_reference(const FeatureCloud& in, double voxel_m, std::size_t out_capacity) {
  test::SortedVoxelGrid grid(in.size());
  FeatureCloud out(out_capacity);
  grid.downsample(in, voxel_m, out);
  return out;
}

bool same_bits(const FeatureCloud& a, const FeatureCloud& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (std::memcmp(a.points()[i].data(), b.points()[i].data(), sizeof(Eigen::Vector3f)) != 0 ||
        a.classes()[i] != b.classes()[i] ||
        std::memcmp(&a.variances()[i], &b.variances()[i], sizeof(float)) != 0)
      return false;
  return true;
}

FeatureCloud random_cloud(std::size_t n, float extent_m, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-extent_m, extent_m), var(0.0f, 0.1f);
  std::uniform_int_distribution<int> cls(0, 5);
  FeatureCloud c(n);
  for (std::size_t i = 0; i < n; ++i) c.push({u(rng), u(rng), u(rng) * 0.1f}, static_cast<PointClass>(cls(rng)), var(rng));
  return c;
}

TEST(VoxelGrid, OneCentroidPerVoxelAndClass) {
  FeatureCloud in(8), out(8);
  in.push({0.1f, 0.1f, 0.1f}, PointClass::Vertical, 0.02f);
  in.push({0.3f, 0.3f, 0.3f}, PointClass::Vertical, 0.04f);
  in.push({0.2f, 0.2f, 0.2f}, PointClass::Traversable);  // same voxel, other class
  in.push({1.2f, 0.2f, 0.2f}, PointClass::Vertical);     // next voxel
  loc::VoxelGrid grid(8);
  test::AllocationCounter counter;
  EXPECT_EQ(grid.downsample(in, 0.5, out), 3u);
  EXPECT_EQ(counter.count(), 0u);
  ASSERT_EQ(out.size(), 3u);
  bool found = false;
  for (std::size_t i = 0; i < out.size(); ++i)
    if (out.classes()[i] == PointClass::Vertical && out.points()[i].x() < 0.5f) {
      EXPECT_NEAR(out.points()[i].x(), 0.2f, 1e-6f);
      EXPECT_NEAR(out.variances()[i], 0.03f, 1e-6f);
      found = true;
    }
  EXPECT_TRUE(found);
}

TEST(VoxelGrid, TheRealScanDownsamplesToTheSameBitsAsSortingEveryPoint) {
  const auto raw = tools::read_cloud(test::data_path("koide3-fast_gicp/251370668.pcd").string());
  const FeatureCloud in = test::to_feature_cloud(raw.points);
  for (const double voxel : {0.1, 0.25, 1.0}) {
    loc::VoxelGrid grid(in.size());
    FeatureCloud out(in.size());
    const std::size_t n = grid.downsample(in, voxel, out);
    EXPECT_EQ(n, out.size());
    EXPECT_LT(n, in.size() / 2) << voxel;
    EXPECT_TRUE(same_bits(out, sorted_reference(in, voxel, in.size()))) << "voxel " << voxel;
  }
}

TEST(VoxelGrid, RandomCloudsWithEveryClassMatchTheSortAndReuseLeavesNoTrace) {
  loc::VoxelGrid grid(60000);
  FeatureCloud out(60000);
  for (unsigned seed = 1; seed <= 4; ++seed) {  // one grid reused: a call must leave it empty
    const FeatureCloud in = random_cloud(50000 + 2500 * seed, 5.0f * static_cast<float>(seed), seed);
    grid.downsample(in, 0.2, out);
    EXPECT_TRUE(same_bits(out, sorted_reference(in, 0.2, out.capacity()))) << "seed " << seed;
  }
}

TEST(VoxelGrid, AFullOutputKeepsTheLowestKeysAndPointsPastTheCapacityAreIgnored) {
  const FeatureCloud in = random_cloud(20000, 20.0f, 7);
  loc::VoxelGrid grid(in.size());
  FeatureCloud out(500);
  EXPECT_EQ(grid.downsample(in, 0.1, out), 500u);
  EXPECT_TRUE(same_bits(out, sorted_reference(in, 0.1, 500)));

  loc::VoxelGrid small(1000);  // only the first 1000 points are seen
  FeatureCloud first(1000), all(in.size());
  for (std::size_t i = 0; i < 1000; ++i) first.push(in.points()[i], in.classes()[i], in.variances()[i]);
  small.downsample(in, 0.1, all);
  EXPECT_TRUE(same_bits(all, sorted_reference(first, 0.1, in.size())));
}

TEST(VoxelGrid, FarPointsClampedIntoTheEdgeVoxelAndANonPositiveVoxelWritesNothing) {
  FeatureCloud in(4), out(4);
  in.push({1e9f, 0, 0}, PointClass::Unknown);
  in.push({2e9f, 0, 0}, PointClass::Unknown);  // both beyond the key's 2^20 voxels: one key
  loc::VoxelGrid grid(4);
  EXPECT_EQ(grid.downsample(in, 0.5, out), 1u);
  EXPECT_TRUE(same_bits(out, sorted_reference(in, 0.5, 4)));
  EXPECT_EQ(grid.downsample(in, 0.0, out), 0u);
  EXPECT_EQ(grid.downsample(in, std::nan(""), out), 0u);
  EXPECT_TRUE(out.empty());
}

}  // namespace
}  // namespace tnr
