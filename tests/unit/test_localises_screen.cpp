// The envelope's screen in front of LOCALISES (`tnr prune --envelope`): pairs the GP is sure
// of are decided without ICP, unsure ones are left to it, and a prune whose every pair is
// decided never loads a cloud.
#include <gtest/gtest.h>

#include <atomic>

#include "tnr/localisation/envelope/localises_screen.hpp"

namespace env = tnr::loc::envelope;

namespace {

// A model of pairs: y = 1 closer than 1 m along the route, 0 beyond; one appearance component.
env::GaussianProcess pair_model() {
  env::TrainingSet set;
  const int n = 40;
  set.X.resize(n, 3);
  set.y.resize(n);
  for (int i = 0; i < n; ++i) {
    const double s = 0.1 * (i + 1);
    set.X.row(i) << 0.5, s, 0.0;
    set.y(i) = s < 1.0 ? 1.0 : 0.0;
  }
  return *env::GaussianProcess::fit(set, {1.0, 0.3, 1.0, 1.0, 0.05});
}

std::vector<env::ScreenNode> nodes_every(double spacing_m, std::size_t n) {
  std::vector<env::ScreenNode> v;
  for (std::size_t k = 0; k < n; ++k) v.push_back({{0.5}, 0.0, spacing_m * static_cast<double>(k)});
  return v;
}

}  // namespace

TEST(LocalisesScreen, NearPairsPassFarOnesFailAndThoseAtTheEdgeAreLeftToIcp) {
  const auto gp = pair_model();
  const env::LocalisesScreen screen(gp, nodes_every(0.05, 80), 0.5, 0.99);
  const auto near = screen.predict(0, 6);  // 0.3 m
  ASSERT_TRUE(near);
  EXPECT_TRUE(near->localises);
  EXPECT_TRUE(near->predicted);
  EXPECT_EQ(near->icp_calls, 0);
  const auto far = screen.predict(0, 60);  // 3 m
  ASSERT_TRUE(far);
  EXPECT_FALSE(far->localises);
  EXPECT_FALSE(screen.predict(0, 19).has_value());  // 0.95 m: between the last pass and the first failure
  EXPECT_FALSE(screen.predict(0, 99).has_value());  // no such node
  // Another appearance width than the model's: never a guess.
  const env::LocalisesScreen wrong(gp, {{{0.5, 0.5}, 0.0, 0.0}, {{0.5, 0.5}, 0.0, 0.3}}, 0.5, 0.99);
  EXPECT_FALSE(wrong.predict(0, 1).has_value());
}

TEST(LocalisesScreen, APruneWhoseEveryPairIsDecidedRunsNoIcpAndLoadsNoCloud) {
  const auto gp = pair_model();
  const env::LocalisesScreen screen(gp, nodes_every(0.1, 30), 0.5, 0.6);  // sure of every pair at 0.6
  std::vector<tnr::loc::RelativeEdge> dense(29);
  for (auto& e : dense) e.T.translation() = Eigen::Vector3d(0.1, 0, 0);
  std::atomic<int> loads{0};
  const tnr::loc::CloudSource clouds = [&](std::size_t) {
    ++loads;
    return std::make_shared<const tnr::mapping::FeatureCloud>();
  };
  tnr::loc::PruneConfig config;
  config.screen = &screen;
  const auto r = tnr::loc::prune(dense, clouds, config);
  EXPECT_EQ(r.graph.icp_calls(), 0u);
  EXPECT_EQ(loads.load(), 0);
  EXPECT_EQ(r.graph.pairs_predicted(), r.graph.tested.size());
  // Each reference reaches 0.9 m (the predicted passes), so about one node in nine is kept.
  EXPECT_LE(r.kept.size(), 6u);
  EXPECT_EQ(r.kept.front(), 0u);
  EXPECT_EQ(r.kept.back(), 29u);
}
