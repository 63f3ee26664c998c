// TargetBuilder: a node's ICP target built on its own thread and taken by a swap, as teach
// uses it. The target taken is the one an in-place build makes (the same registration, bit for
// bit); a newer submit supersedes an older one; the caller's thread allocates nothing.
#include <gtest/gtest.h>

#include <cmath>

#include "alloc_counter.hpp"
#include "tnr/localisation/target_builder.hpp"

namespace {

using namespace tnr;
using loc::IcpStatus;

// A floor, two walls and a post, offset by `shift` along x: enough structure for 6 DoF.
mapping::FeatureCloud room(float shift, std::size_t capacity = 8000) {
  mapping::FeatureCloud c(capacity);
  for (int i = 0; i < 40; ++i)
    for (int j = 0; j < 40; ++j) {
      const float u = 0.1f * static_cast<float>(i), v = 0.1f * static_cast<float>(j);
      c.push({u + shift, v, 0.02f * std::sin(3.0f * u)}, mapping::PointClass::Traversable);
      c.push({u + shift, 4.0f, 0.06f * v}, mapping::PointClass::Vertical);
      if (i < 25) c.push({shift, v, 0.1f * static_cast<float>(i)}, mapping::PointClass::Vertical);
    }
  for (int k = 0; k < 30; ++k) c.push({2.0f + shift, 1.5f, 0.1f * static_cast<float>(k)}, mapping::PointClass::Vertical);
  return c;
}

loc::IcpConfig config() {
  loc::IcpConfig c;
  c.metric = loc::ErrorMetric::Gicp;
  c.normal_method = loc::NormalMethod::Knn;
  c.max_source_points = c.max_target_points = 8000;
  return c;
}

TEST(TargetBuilder, TakesTheTargetAnInPlaceBuildMakes) {
  const auto c = config();
  const auto reference = room(0.0f), scan = room(0.0f);
  Eigen::Isometry3d start = Eigen::Isometry3d::Identity();
  start.translation() << 0.15, -0.1, 0.0;
  loc::IcpTarget in_place(c);
  ASSERT_EQ(in_place.build(reference, 7), IcpStatus::Ready);
  loc::Icp icp(c);
  const auto expected = icp.align(in_place, scan, start, 1);
  ASSERT_TRUE(expected.converged());

  loc::TargetBuilder builder(c, 8000);
  EXPECT_FALSE(builder.pending());
  loc::IcpTarget taken(c);
  bool waited = true;
  EXPECT_EQ(builder.take(taken, waited), IcpStatus::TooFewPoints) << "nothing submitted";
  EXPECT_FALSE(waited);
  builder.submit(reference, 7);
  EXPECT_TRUE(builder.pending());
  EXPECT_EQ(builder.take(taken, waited), IcpStatus::Ready);
  EXPECT_FALSE(builder.pending());
  loc::Icp fresh(c);
  const auto got = fresh.align(taken, scan, start, 1);
  EXPECT_TRUE(got.T_target_source.matrix() == expected.T_target_source.matrix());
  EXPECT_EQ(got.iterations, expected.iterations);
  EXPECT_EQ(builder.take(taken, waited), IcpStatus::TooFewPoints) << "taken once";
}

TEST(TargetBuilder, ANewerSubmitSupersedesAndTheCallerNeverAllocates) {
  const auto c = config();
  loc::TargetBuilder builder(c, 8000);
  loc::IcpTarget target(c);
  const auto a = room(0.0f), b = room(1.0f), sparse = [] {
    mapping::FeatureCloud s(16);
    for (int k = 0; k < 5; ++k) s.push({static_cast<float>(k), 0.0f, 0.0f}, mapping::PointClass::Unknown);
    return s;
  }();
  loc::Icp icp(c);
  bool waited = false;
  {
    test::ThreadAllocationCounter counter;
    for (int round = 0; round < 5; ++round) {
      builder.submit(a, 1);
      builder.submit(b, 2);  // before `a` was taken: only `b` is ever handed out
      EXPECT_EQ(builder.take(target, waited), IcpStatus::Ready);
    }
    EXPECT_EQ(counter.count(), 0u) << "submit() copies into storage sized at construction; take() swaps";
  }
  // The target taken is b's: b registers onto it without moving, and a (b moved 1 m back
  // along x) comes out 1 m forward. Had a's target been handed out, both would be 1 m off.
  const auto rb = icp.align(target, b, Eigen::Isometry3d::Identity(), 1);
  EXPECT_TRUE(rb.converged());
  EXPECT_LT(rb.T_target_source.translation().norm(), 1e-3);
  EXPECT_LT((icp.align(target, a, Eigen::Isometry3d::Identity(), 1).T_target_source.translation() -
             Eigen::Vector3d(1.0, 0.0, 0.0)).norm(), 0.05);

  builder.submit(sparse, 3);
  EXPECT_EQ(builder.take(target, waited), IcpStatus::TooFewPoints) << "a cloud too small for a target says so";
  EXPECT_FALSE(target.ready());
}

}  // namespace
