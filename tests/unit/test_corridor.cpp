// The envelope as a decision: P(success) from a prediction, a node's corridor from its
// predictions across offsets (localisation/envelope/corridor.hpp).
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "tnr/localisation/envelope/corridor.hpp"

namespace env = tnr::loc::envelope;

TEST(Corridor, SuccessProbabilityIsTheNormalTailAboveTheThreshold) {
  EXPECT_NEAR(env::success_probability({0.8, 0.01}, 0.8), 0.5, 1e-12);  // the mean on the threshold
  EXPECT_NEAR(env::success_probability({0.9, 0.01}, 0.8), 0.841344746, 1e-8);  // one sd above: Phi(1)
  EXPECT_NEAR(env::success_probability({0.6, 0.01}, 0.8), 0.022750132, 1e-8);  // two below: Phi(-2)
  EXPECT_EQ(env::success_probability({0.9, 0.0}, 0.8), 1.0);  // no spread: a step, not a NaN
  EXPECT_EQ(env::success_probability({0.7, 0.0}, 0.8), 0.0);
}

TEST(Corridor, ItIsTheStretchAroundThePathThatPassesAndStopsAtTheFirstGridOffsetThatFails) {
  const std::vector<double> d = {-1.0, -0.75, -0.5, -0.25, 0.0, 0.25, 0.5, 0.75, 1.0};
  // Passes from -0.5 to +0.75, and again at -1 beyond a gap: the gap ends the corridor.
  const std::vector<double> p = {0.95, 0.2, 0.91, 0.99, 0.99, 0.97, 0.92, 0.9, 0.3};
  const env::Corridor c = env::corridor_from(d, p, 0.9);
  EXPECT_TRUE(c.on_path);
  EXPECT_DOUBLE_EQ(c.left_m, 0.75);  // 0.9 is at the level: inside
  EXPECT_DOUBLE_EQ(c.right_m, 0.5);
  const env::Corridor strict = env::corridor_from(d, p, 0.95);
  EXPECT_DOUBLE_EQ(strict.left_m, 0.25);
  EXPECT_DOUBLE_EQ(strict.right_m, 0.25);
}

TEST(Corridor, APathThatFailsItselfHasNoCorridorAndAFullPassHasTheWholeGrid) {
  const std::vector<double> d = {-1.0, -0.5, 0.0, 0.5, 1.0};
  const env::Corridor none = env::corridor_from(d, std::vector<double>{0.99, 0.99, 0.5, 0.99, 0.99}, 0.9);
  EXPECT_FALSE(none.on_path);
  EXPECT_EQ(none.left_m, 0.0);
  EXPECT_EQ(none.right_m, 0.0);
  const env::Corridor all = env::corridor_from(d, std::vector<double>(5, 0.99), 0.9);
  EXPECT_DOUBLE_EQ(all.left_m, 1.0);
  EXPECT_DOUBLE_EQ(all.right_m, 1.0);
  // A grid that is one-sided: the side it lacks is 0, not a guess; NaN fails.
  const env::Corridor left_only = env::corridor_from(std::vector<double>{0.0, 0.5}, std::vector<double>{0.99, NAN}, 0.9);
  EXPECT_TRUE(left_only.on_path);
  EXPECT_EQ(left_only.left_m, 0.0);
  EXPECT_EQ(left_only.right_m, 0.0);
  EXPECT_FALSE(env::corridor_from({}, {}, 0.9).on_path);
}
