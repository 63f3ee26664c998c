// ScanGround: the lowest return near a point, from the current scan only: it picks the lowest
// bin within the radius (not farther), knows nothing outside its grid, and forgets on clear().
#include <gtest/gtest.h>

#include "runtime/scan_ground.hpp"

namespace {

using tnr::runtime::ScanGround;

TEST(ScanGround, TheLowestReturnWithinTheRadiusAndNoneFartherAway) {
  ScanGround g(5.0, 3.0);
  g.add({2.0f, 0.0f, 0.40f});   // the point itself
  g.add({2.2f, 0.1f, 0.05f});   // ground 0.22 m away: within 0.3 m
  g.add({2.0f, 0.9f, -0.50f});  // lower, but 0.9 m away
  const auto low = g.lowest_near({2.0f, 0.0f, 0.40f}, 0.3);
  ASSERT_TRUE(low.has_value());
  EXPECT_FLOAT_EQ(*low, 0.05f);
  EXPECT_FLOAT_EQ(*g.lowest_near({2.0f, 0.9f, 0.0f}, 0.3), -0.50f);
}

TEST(ScanGround, OutsideTheGridOrAfterClearThereIsNoGround) {
  ScanGround g(5.0, 3.0);
  g.add({-0.5f, 0.0f, 0.0f});  // behind the robot: not in the box ahead
  g.add({2.0f, 9.0f, 0.0f});   // far to the side
  EXPECT_FALSE(g.lowest_near({-0.5f, 0.0f, 0.0f}, 0.3).has_value());
  EXPECT_FALSE(g.lowest_near({2.0f, 9.0f, 0.0f}, 0.3).has_value());
  g.add({1.0f, 1.0f, 0.2f});
  ASSERT_TRUE(g.lowest_near({1.0f, 1.0f, 0.2f}, 0.3).has_value());
  g.clear();
  EXPECT_FALSE(g.lowest_near({1.0f, 1.0f, 0.2f}, 0.3).has_value());
}

}  // namespace
