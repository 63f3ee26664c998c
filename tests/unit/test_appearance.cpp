// The envelope's appearance descriptors of a node's local map (seed 001 eq. 1, for LiDAR).
#include <gtest/gtest.h>

#include <numeric>

#include "tnr/localisation/envelope/appearance.hpp"

namespace tnr::loc::envelope {
namespace {

using mapping::FeatureCloud;
using mapping::PointClass;

double sum(const std::vector<double>& v) { return std::accumulate(v.begin(), v.end(), 0.0); }

TEST(Appearance, TheClassHistogramIsEachClassShareOfThePointsWithin30Metres) {
  FeatureCloud m(10);
  m.push({1, 0, 0}, PointClass::Traversable);
  m.push({2, 0, 0}, PointClass::Traversable);
  m.push({0, 3, 1}, PointClass::Vertical);
  m.push({0, -4, 1}, PointClass::Edge);
  m.push({40, 0, 0}, PointClass::Vertical);  // beyond the outer ring: left out
  const auto h = describe(m, Descriptor::ClassHistogram);
  ASSERT_EQ(h.size(), descriptor_size(Descriptor::ClassHistogram));
  EXPECT_DOUBLE_EQ(h[static_cast<std::size_t>(PointClass::Traversable)], 0.5);
  EXPECT_DOUBLE_EQ(h[static_cast<std::size_t>(PointClass::Vertical)], 0.25);
  EXPECT_DOUBLE_EQ(h[static_cast<std::size_t>(PointClass::Edge)], 0.25);
  EXPECT_DOUBLE_EQ(sum(h), 1.0);
}

TEST(Appearance, RingSectorsPlaceEachPointByRangeAndAzimuth) {
  FeatureCloud m(4);
  m.push({3, 0.01f, 0}, PointClass::Unknown);   // ring 0 (0-5 m), azimuth ~0: sector 4 of 8 (from -pi)
  m.push({-12, -0.01f, 0}, PointClass::Unknown);  // ring 2 (10-20 m), azimuth ~-pi: sector 0
  const auto h = describe(m, Descriptor::RingSector);
  ASSERT_EQ(h.size(), 32u);
  EXPECT_DOUBLE_EQ(h[0 * 8 + 4], 0.5);
  EXPECT_DOUBLE_EQ(h[2 * 8 + 0], 0.5);
  EXPECT_DOUBLE_EQ(sum(h), 1.0);
}

TEST(Appearance, GeometryTellsALineFromAPlaneFromAScatter) {
  FeatureCloud line(100), plane(400), scatter(512);
  for (int i = 0; i < 100; ++i) line.push({6.0f + 0.03f * static_cast<float>(i), 0.5f, 0.2f}, PointClass::Unknown);  // ring 1
  for (int i = 0; i < 20; ++i)
    for (int j = 0; j < 20; ++j) plane.push({6.0f + 0.1f * static_cast<float>(i), 0.1f * static_cast<float>(j), 0}, PointClass::Unknown);
  for (int i = 0; i < 8; ++i)
    for (int j = 0; j < 8; ++j)
      for (int k = 0; k < 8; ++k)
        scatter.push({6.0f + 0.1f * static_cast<float>(i), 0.1f * static_cast<float>(j), 0.1f * static_cast<float>(k)}, PointClass::Unknown);
  const auto l = describe(line, Descriptor::Geometry), p = describe(plane, Descriptor::Geometry),
             s = describe(scatter, Descriptor::Geometry);
  ASSERT_EQ(l.size(), 16u);
  // Ring 1's block: share, linearity, planarity, scattering.
  EXPECT_DOUBLE_EQ(l[4], 1.0);
  EXPECT_GT(l[5], 0.99);
  EXPECT_GT(p[6], 0.99);
  EXPECT_GT(s[7], 0.99);
  EXPECT_DOUBLE_EQ(l[0], 0.0);  // nothing in ring 0
}

TEST(Appearance, AnEmptyMapDescribesAsZerosAndTheNamesRoundTrip) {
  const FeatureCloud empty(1);
  for (const Descriptor d : {Descriptor::ClassHistogram, Descriptor::RingSector, Descriptor::Geometry}) {
    const auto v = describe(empty, d);
    EXPECT_EQ(v.size(), descriptor_size(d));
    EXPECT_DOUBLE_EQ(sum(v), 0.0);
    EXPECT_EQ(descriptor_from_string(to_string(d)), d);
  }
  EXPECT_FALSE(descriptor_from_string("bag_of_words"));
}

}  // namespace
}  // namespace tnr::loc::envelope
