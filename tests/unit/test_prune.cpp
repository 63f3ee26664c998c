// The pruner (seed 000, Section III): the localisability graph and its early stop, Dijkstra,
// the compounded edges, determinism across thread counts, and the environment ordering of
// Table I on simulated dense maps.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <atomic>
#include <cmath>
#include <map>
#include <mutex>
#include <numbers>
#include <random>
#include <set>

#include "test_support.hpp"
#include "prune_sim_map.hpp"
#include "tnr/icp_settings.hpp"
#include "tnr/localisation/prune.hpp"
#include "tnr/localisation/prune_study.hpp"

namespace tnr::loc {
namespace {

// A hand-made localisability: `ok` lists the pairs (k, l) whose LOCALISES holds; every call is
// recorded so the early stop can be checked.
struct FakeLocalisability {
  std::set<std::pair<std::size_t, std::size_t>> ok;
  std::mutex mutex;
  std::vector<std::pair<std::size_t, std::size_t>> calls;
  std::map<std::size_t, int> references;  // set_reference calls per k
};

class FakeTester final : public PairTester {
 public:
  explicit FakeTester(FakeLocalisability& f) : f_(f) {}
  void set_reference(std::size_t k) override {
    k_ = k;
    std::lock_guard lock(f_.mutex);
    ++f_.references[k];
  }
  PairVerdict test(std::size_t l) override {
    std::lock_guard lock(f_.mutex);
    f_.calls.emplace_back(k_, l);
    PairVerdict v;
    v.localises = f_.ok.count({k_, l}) > 0;
    v.icp_calls = v.localises ? 25 : 1;
    v.max_e_t = v.localises ? 0.01 : 1.0;
    return v;
  }

 private:
  FakeLocalisability& f_;
  std::size_t k_ = 0;
};

LocalisabilityGraph build(FakeLocalisability& f, std::size_t nodes, int threads = 1, std::size_t max_reach = 0,
                          ReachSearch search = ReachSearch::Linear) {
  GraphBuildOptions o;
  o.threads = threads;
  o.max_reach = max_reach;
  o.reach_search = search;
  return build_localisability_graph(nodes, [&] { return std::make_unique<FakeTester>(f); }, o);
}

// Seed 000 Fig. 2's shape: n0 reaches n2, n2 reaches n5, the rest only its neighbour.
TEST(LocalisabilityGraph, DijkstraKeepsTheFewestNodes) {
  FakeLocalisability f;
  f.ok = {{0, 1}, {0, 2}, {1, 2}, {2, 3}, {2, 4}, {2, 5}, {3, 4}, {4, 5}};
  const auto g = build(f, 6);
  EXPECT_EQ(fewest_nodes_path(g), (std::vector<std::size_t>{0, 2, 5}));
}

// Gallop on a monotone localisability (node k localises up to k + reach(k)): the same edges and
// path as the seed's linear search, from O(log reach) pairs per reference.
TEST(LocalisabilityGraph, GallopGivesTheLinearGraphFromFewerPairsWhenMonotone) {
  const std::size_t nodes = 120;
  FakeLocalisability lin, gal;
  for (std::size_t k = 0; k < nodes; ++k) {
    const std::size_t reach = 10 + (k * 7) % 31;  // 10 .. 40 nodes ahead, uneven (open ground)
    for (std::size_t l = k + 1; l <= std::min(nodes - 1, k + reach); ++l) lin.ok.insert({k, l});
  }
  gal.ok = lin.ok;
  const auto a = build(lin, nodes);
  const auto b = build(gal, nodes, 2, 0, ReachSearch::Gallop);
  EXPECT_EQ(a.edges(), b.edges());
  EXPECT_EQ(fewest_nodes_path(a), fewest_nodes_path(b));
  EXPECT_EQ(a.pairs_run(), lin.calls.size());
  EXPECT_EQ(b.pairs_run(), gal.calls.size());
  EXPECT_LT(gal.calls.size() * 2, lin.calls.size());
  // Every untested edge is marked inferred and never counted as an ICP.
  std::size_t inferred = 0;
  for (const auto& p : b.tested) {
    if (!p.inferred) continue;
    ++inferred;
    EXPECT_TRUE(p.verdict.localises);
    EXPECT_EQ(p.verdict.icp_calls, 0);
  }
  EXPECT_EQ(inferred, b.tested.size() - b.pairs_run());
  EXPECT_GT(inferred, 0u);
}

// Where the assumption fails (an isolated failure inside the reach), gallop may jump over it:
// the documented difference from the seed's search.
TEST(LocalisabilityGraph, GallopCanStepOverAnIsolatedFailure) {
  FakeLocalisability lin, gal;
  lin.ok = {{0, 1}, {0, 2}, {0, 4}, {1, 2}, {2, 3}, {2, 4}, {3, 4}};  // (0, 3) fails, (0, 4) holds
  gal.ok = lin.ok;
  const auto a = build(lin, 5);
  const auto b = build(gal, 5, 1, 0, ReachSearch::Gallop);
  EXPECT_EQ(fewest_nodes_path(a), (std::vector<std::size_t>{0, 2, 4}));
  EXPECT_EQ(fewest_nodes_path(b), (std::vector<std::size_t>{0, 4}));  // probes 1, 2, 4: never 3
}

TEST(LocalisabilityGraph, EarlyStopSkipsEveryLaterPairOfAReference) {
  FakeLocalisability f;
  // (0, 3) fails, so (0, 4) and (0, 5) are never tried although (0, 5) would succeed: the path
  // cannot use it.
  f.ok = {{0, 1}, {0, 2}, {0, 4}, {0, 5}, {1, 2}, {2, 3}, {3, 4}, {4, 5}};
  const auto g = build(f, 6);
  std::set<std::pair<std::size_t, std::size_t>> called(f.calls.begin(), f.calls.end());
  EXPECT_EQ(called.size(), f.calls.size()) << "a pair tested twice";
  EXPECT_TRUE(called.count({0, 3}));
  EXPECT_FALSE(called.count({0, 4}));
  EXPECT_FALSE(called.count({0, 5}));
  // Per k: l = k+1 .. first failure. k=0: 1,2,3(fail); k=1: 2,3(fail); k=2: 3,4(fail);
  // k=3: 4,5(fail... (3,5) not in ok); k=4: 5.
  const std::vector<std::pair<std::size_t, std::size_t>> expected = {
      {0, 1}, {0, 2}, {0, 3}, {1, 2}, {1, 3}, {2, 3}, {2, 4}, {3, 4}, {3, 5}, {4, 5}};
  EXPECT_EQ(std::vector(called.begin(), called.end()), expected);
  EXPECT_EQ(g.tested.size(), expected.size());
  for (const auto& [k, n] : f.references) EXPECT_EQ(n, 1) << "reference " << k << " built more than once";
  EXPECT_EQ(fewest_nodes_path(g), (std::vector<std::size_t>{0, 2, 3, 4, 5}));
  EXPECT_EQ(g.icp_calls(), 6u * 25u + 4u * 1u);
}

TEST(LocalisabilityGraph, ConsecutiveNodesAreAlwaysLinked) {
  FakeLocalisability f;  // nothing localises, not even neighbours
  const auto g = build(f, 5);
  EXPECT_EQ(g.tested.size(), 4u);  // one failed pair per reference, then the early stop
  EXPECT_EQ(g.edges().size(), 4u);
  EXPECT_EQ(fewest_nodes_path(g), (std::vector<std::size_t>{0, 1, 2, 3, 4}));
}

TEST(LocalisabilityGraph, FirstAndLastKeptEvenWhenEverythingLocalises) {
  FakeLocalisability f;
  for (std::size_t k = 0; k < 8; ++k)
    for (std::size_t l = k + 1; l < 8; ++l) f.ok.insert({k, l});
  const auto g = build(f, 8);
  EXPECT_EQ(fewest_nodes_path(g), (std::vector<std::size_t>{0, 7}));
  EXPECT_EQ(g.tested.size(), 28u);  // all pairs: no failure to stop at
}

TEST(LocalisabilityGraph, TinyGraphs) {
  FakeLocalisability f;
  EXPECT_TRUE(fewest_nodes_path(build(f, 0)).empty());
  EXPECT_EQ(fewest_nodes_path(build(f, 1)), (std::vector<std::size_t>{0}));
  EXPECT_EQ(fewest_nodes_path(build(f, 2)), (std::vector<std::size_t>{0, 1}));
  EXPECT_TRUE(f.calls.size() == 1u);  // only (0, 1)
}

TEST(LocalisabilityGraph, MaxReachBoundsThePairs) {
  FakeLocalisability f;
  for (std::size_t k = 0; k < 10; ++k)
    for (std::size_t l = k + 1; l < 10; ++l) f.ok.insert({k, l});
  const auto g = build(f, 10, 1, 3);
  for (const auto& p : g.tested) EXPECT_LE(p.l - p.k, 3u);
  EXPECT_EQ(fewest_nodes_path(g), (std::vector<std::size_t>{0, 3, 6, 9}));
}

TEST(LocalisabilityGraph, SameGraphWhateverTheThreadCount) {
  // A random localisability with reaches of 0..6 nodes.
  std::mt19937 rng(7);
  FakeLocalisability a, b;
  for (std::size_t k = 0; k < 200; ++k) {
    const std::size_t reach = rng() % 7;
    for (std::size_t l = k + 1; l <= k + reach; ++l) a.ok.insert({k, l});
    if (rng() % 3 == 0) a.ok.insert({k, k + reach + 2});  // beyond a failure: never used
  }
  b.ok = a.ok;
  const auto g1 = build(a, 200, 1), g4 = build(b, 200, 4);
  ASSERT_EQ(g1.tested.size(), g4.tested.size());
  for (std::size_t i = 0; i < g1.tested.size(); ++i) {
    EXPECT_EQ(g1.tested[i].k, g4.tested[i].k);
    EXPECT_EQ(g1.tested[i].l, g4.tested[i].l);
    EXPECT_EQ(g1.tested[i].verdict.localises, g4.tested[i].verdict.localises);
  }
  EXPECT_EQ(fewest_nodes_path(g1), fewest_nodes_path(g4));
}

TEST(LocalisabilityGraph, StopCancelsTheBuild) {
  FakeLocalisability f;
  for (std::size_t k = 0; k < 50; ++k) f.ok.insert({k, k + 1});
  std::stop_source stop;
  GraphBuildOptions o;
  o.stop = stop.get_token();
  std::size_t reports = 0;
  o.progress = [&](const GraphProgress& p) {
    ++reports;
    EXPECT_EQ(p.references_total, 49u);
    if (p.references_done == 10) stop.request_stop();
  };
  const auto g = build_localisability_graph(50, [&] { return std::make_unique<FakeTester>(f); }, o);
  EXPECT_TRUE(g.cancelled);
  EXPECT_EQ(reports, 10u);
  EXPECT_LT(g.tested.size(), 49u * 2u);
}

Eigen::Isometry3d pose(double x, double y, double yaw, double z = 0, double pitch = 0) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()))
                   .toRotationMatrix();
  T.translation() = Eigen::Vector3d(x, y, z);
  return T;
}

TEST(CompoundEdges, KeptEdgesReproduceTheDenseChain) {
  std::vector<RelativeEdge> dense;
  for (int i = 0; i < 12; ++i) {
    RelativeEdge e;
    e.T = pose(0.2, 0.01 * i, 0.05 * std::sin(i), 0.005 * i, 0.01);
    e.covariance = Covariance6::Identity() * (1e-4 * (1 + i));
    dense.push_back(e);
  }
  const std::vector<std::size_t> kept = {0, 3, 4, 9, 12};
  const auto edges = kept_edges(dense, kept);
  ASSERT_EQ(edges.size(), kept.size() - 1);
  // The kept chain's product is the dense chain's product (eq. 3 both ways).
  Eigen::Isometry3d dense_T = Eigen::Isometry3d::Identity(), kept_T = Eigen::Isometry3d::Identity();
  for (const auto& e : dense) dense_T = dense_T * e.T;
  for (const auto& e : edges) kept_T = kept_T * e.T;
  EXPECT_LT((dense_T.matrix() - kept_T.matrix()).norm(), 1e-12);
  // Edge 3 -> 4 is the dense edge itself.
  EXPECT_LT((edges[1].T.matrix() - dense[3].T.matrix()).norm(), 1e-15);
  EXPECT_LT((edges[1].covariance - dense[3].covariance).norm(), 1e-15);
  // First-order compounding is associative: the kept edges compounded again give the same
  // covariance as the whole dense chain at once.
  const RelativeEdge whole = compound_edges(dense), via_kept = compound_edges(edges);
  EXPECT_LT((whole.covariance - via_kept.covariance).norm(), 1e-12);
  EXPECT_LT((whole.T.matrix() - via_kept.T.matrix()).norm(), 1e-12);
  EXPECT_THROW(kept_edges(dense, std::vector<std::size_t>{0, 13}), std::invalid_argument);
}

TEST(CompoundEdges, CovarianceRotatesAndGrowsWithTheLeverArm) {
  // Two steps: 1 m forward then a left turn of 90 deg; the second step is uncertain in its own
  // x only. Seen from the first frame that uncertainty lies along y... after the turn, i.e. the
  // first step's rotation (none) leaves it along x; a yaw variance in the second step does not
  // move the origin of the second frame, but a yaw variance in the first swings the second by
  // its 1 m lever arm along y.
  RelativeEdge a, b;
  a.T = pose(1.0, 0, std::numbers::pi / 2);
  b.T = pose(1.0, 0, 0);
  b.covariance(0, 0) = 0.04;  // second step: x variance in its own frame
  a.covariance(5, 5) = 0.01;  // first step: yaw variance
  const RelativeEdge c = compound_edges(std::vector<RelativeEdge>{a, b});
  // b's x is a's y after the 90 deg turn.
  EXPECT_NEAR(c.covariance(1, 1), 0.04, 1e-12);
  EXPECT_NEAR(c.covariance(0, 0), 0.0, 1e-12);
  EXPECT_NEAR(c.covariance(5, 5), 0.01, 1e-12);
  // Check against sampling: perturb a's yaw (left perturbation) and b's x, compare the spread
  // of the end point.
  std::mt19937 rng(3);
  std::normal_distribution<double> n01;
  Eigen::Matrix<double, 6, 6> sample_cov = Eigen::Matrix<double, 6, 6>::Zero();
  const int N = 20000;
  for (int i = 0; i < N; ++i) {
    const Eigen::Isometry3d Ta = pose(0, 0, 0.1 * n01(rng)) * a.T;
    const Eigen::Isometry3d Tb = pose(0.2 * n01(rng), 0, 0) * b.T;
    const Eigen::Isometry3d err = (Ta * Tb) * c.T.inverse();  // the left error exp(xi)
    Eigen::Matrix<double, 6, 1> xi;
    xi.head<3>() = err.translation();
    xi.tail<3>() = Eigen::AngleAxisd(err.linear()).angle() * Eigen::AngleAxisd(err.linear()).axis();
    sample_cov += xi * xi.transpose() / N;
  }
  EXPECT_NEAR(sample_cov(1, 1), c.covariance(1, 1), 0.004);
  EXPECT_NEAR(sample_cov(5, 5), c.covariance(5, 5), 0.001);
  EXPECT_NEAR(sample_cov(1, 5), c.covariance(1, 5), 0.002);
}

TEST(NodeCloudCache, BoundedAndLoadsOnce) {
  std::atomic<int> loads{0};
  NodeCloudCache cache(
      [&](std::size_t i) {
        ++loads;
        mapping::FeatureCloud c(1);
        c.push(Eigen::Vector3f(static_cast<float>(i), 0, 0), mapping::PointClass::Unknown);
        return c;
      },
      3);
  const auto src = cache.source();
  EXPECT_EQ(src(1)->points()[0].x(), 1.0f);
  src(1);
  src(2);
  src(3);
  EXPECT_EQ(loads.load(), 3);
  src(4);        // evicts 1 (least recently used)
  src(2);        // still cached
  EXPECT_EQ(loads.load(), 4);
  src(1);
  EXPECT_EQ(loads.load(), 5);
  EXPECT_EQ(cache.loads(), 5u);
}

// ---- on simulated dense maps (real ICP) ----

IcpConfig shipped_icp() { return tools::load_icp_settings(tnr::test::config_dir() + "/icp.yaml").icp; }

struct SimCase {
  testing::SimDenseMap map;
  CloudSource source() const {
    return [this](std::size_t i) {
      return std::shared_ptr<const mapping::FeatureCloud>(&map.clouds[i], [](const mapping::FeatureCloud*) {});
    };
  }
};

// Coarser scans than the shipped ICP input (0.5 m voxels, 0.8 deg azimuth steps, 50 m range)
// keep every ICP a few milliseconds: these tests check the pruner's logic and the worlds'
// ordering, not the ICP's accuracy (bench_prune measures the full-resolution figures).
SimCase sim_case(const std::string& world, std::size_t nodes, double start_m) {
  testing::SimMapOptions o;
  o.world = world;
  o.nodes = nodes;
  o.start_m = start_m;
  o.voxel_m = 0.5;
  o.azimuth_step_deg = 0.8;
  o.max_range_m = 50.0;
  return {testing::make_sim_dense_map(o)};
}

TEST(PruneSim, DeterministicAndThreadCountIndependent) {
  const SimCase s = sim_case("terrace", 10, 4.0);
  PruneConfig c;
  c.icp = shipped_icp();
  c.localises.samples = 6;  // the property is about determinism, not the verdicts' quality
  c.max_reach = 5;
  c.threads = 1;
  const PruneResult r1 = prune(s.map.edges, s.source(), c);
  c.threads = 2;
  const PruneResult r2 = prune(s.map.edges, s.source(), c);
  ASSERT_EQ(r1.graph.tested.size(), r2.graph.tested.size());
  for (std::size_t i = 0; i < r1.graph.tested.size(); ++i) {
    const auto &a = r1.graph.tested[i], &b = r2.graph.tested[i];
    EXPECT_EQ(a.k, b.k);
    EXPECT_EQ(a.l, b.l);
    EXPECT_EQ(a.verdict.localises, b.verdict.localises);
    EXPECT_EQ(a.verdict.max_e_t, b.verdict.max_e_t);  // bitwise: same seeds, same arithmetic
    EXPECT_EQ(a.verdict.max_e_r, b.verdict.max_e_r);
    EXPECT_EQ(a.verdict.icp_calls, b.verdict.icp_calls);
  }
  EXPECT_EQ(r1.kept, r2.kept);
  EXPECT_EQ(r1.kept.front(), 0u);
  EXPECT_EQ(r1.kept.back(), 9u);
  EXPECT_LT(r1.kept.size(), 10u) << "nothing pruned on open ground at 0.2 m spacing";
  // The first reference is tried against its neighbour at least; a neighbour 0.2 m away
  // localises with these disturbances.
  EXPECT_TRUE(r1.graph.tested.front().verdict.localises);
  EXPECT_EQ(r1.edges.size(), r1.kept.size() - 1);
}

// The route repeat reads its cross-track from: one stretch per kept node, the node itself and
// then every dense node up to the next kept one as LOCALISES's ICP saw it from there, not as the
// teach chain put it. Here the chain is made to drift: every dropped node's pose, and every kept
// node's but the first, is moved 10 cm sideways; a stretch's first point is its node's pose
// exactly, every other point lies on the true position (the ICP saw the true scans).
TEST(PruneSim, TheRouteIsSeenFromTheKeptNodesNotTheDriftingChain) {
  const SimCase s = sim_case("terrace", 10, 4.0);
  PruneConfig c;
  c.icp = shipped_icp();
  c.localises.samples = 6;
  c.max_reach = 6;
  c.threads = 2;
  const PruneResult r = prune(s.map.edges, s.source(), c);
  ASSERT_LT(r.kept.size(), 10u);
  std::vector<Eigen::Isometry3d> drifted = s.map.poses;
  std::vector<bool> kept(10, false);
  for (std::size_t k : r.kept) kept[k] = true;
  for (std::size_t l = 1; l < 10; ++l) drifted[l].translation() += drifted[l].linear() * Eigen::Vector3d(0, 0.10, 0);
  const KeptRoute route = route_seen_from_kept(r, drifted);
  ASSERT_EQ(route.spans.size(), r.kept.size());
  ASSERT_EQ(route.points.size(), 10 + r.kept.size() - 1);
  for (std::size_t i = 0; i < r.kept.size(); ++i) {
    const std::size_t k = r.kept[i], begin = route.spans[i];
    EXPECT_EQ(route.points[begin], drifted[k].translation().head<2>()) << "stretch " << i;
    if (i + 1 == r.kept.size()) {
      EXPECT_EQ(begin + 1, route.points.size());  // the last node's stretch is itself
      continue;
    }
    ASSERT_EQ(route.spans[i + 1] - begin, r.kept[i + 1] - k + 1);  // k, then k+1 .. the next kept
    for (std::size_t l = k + 1; l <= r.kept[i + 1]; ++l) {
      const Eigen::Vector2d truth = s.map.poses[l].translation().head<2>();
      const Eigen::Vector2d seen = route.points[begin + (l - k)];
      // Seen from k: the ICP's position relative to k (k itself drifted only for i > 0).
      const Eigen::Vector2d expected = (drifted[k] * (s.map.poses[k].inverse() * s.map.poses[l].translation())).head<2>();
      EXPECT_LT((seen - expected).norm(), 0.03) << "node " << l << " from " << k;
      if (k == 0) {
        EXPECT_LT((seen - truth).norm(), 0.03) << l;
      }
    }
  }
}

// Seed 000 Table I: a straight hallway prunes harder than the forest (45.3 % vs 60.9 %). The
// same number of nodes (same 0.2 m spacing) on both, the seed's 25 samples, the shipped ICP
// input resolution (0.25 m voxels; on the coarse 0.5 m scans of the other tests the corridor's
// ICP turns degenerate and the ordering inverts, see docs/prune.md). ~10 s on the 2-vCPU VM.
TEST(PruneSim, HallwayKeepsAFractionBelowTheForest) {
  PruneConfig c;
  c.icp = shipped_icp();
  c.threads = 2;
  const auto full = [](const std::string& world) {
    testing::SimMapOptions o;
    o.world = world;
    o.nodes = 80;
    o.start_m = 4.0;
    return SimCase{testing::make_sim_dense_map(o)};
  };
  const SimCase hallway = full("hallway"), forest = full("forest");
  const PruneResult h = prune(hallway.map.edges, hallway.source(), c);
  const PruneResult f = prune(forest.map.edges, forest.source(), c);
  const double fh = static_cast<double>(h.kept.size()) / 80.0, ff = static_cast<double>(f.kept.size()) / 80.0;
  std::printf("fraction kept: hallway %.3f (%zu/80, %zu ICPs, %.1f s), forest %.3f (%zu/80, %zu ICPs, %.1f s)\n", fh,
              h.kept.size(), h.graph.icp_calls(), h.seconds, ff, f.kept.size(), f.graph.icp_calls(), f.seconds);
  EXPECT_LT(fh + 0.1, ff);
}

TEST(PruneStudy, ErrorsGrowWithDistanceAndRowsAreOrdered) {
  const SimCase s = sim_case("terrace", 12, 4.0);
  StudyConfig sc;
  sc.node = 2;
  sc.repeats = 4;
  sc.threads = 2;
  const auto rows = study_error_vs_distance(s.map.edges, s.source(), shipped_icp(), sc);
  ASSERT_EQ(rows.size(), 9u * 4u);
  EXPECT_EQ(rows.front().l, 3u);
  EXPECT_EQ(rows.front().repeat, 0);
  EXPECT_EQ(rows.back().l, 11u);
  EXPECT_NEAR(rows.front().distance_m, 0.2, 1e-6);
  // Undisturbed and 0.2 m apart: ICP stays at the truth.
  for (int r = 0; r < 4; ++r) EXPECT_LT(rows[static_cast<std::size_t>(r)].e_t, 0.05);
  sc.threads = 1;
  const auto again = study_error_vs_distance(s.map.edges, s.source(), shipped_icp(), sc);
  for (std::size_t i = 0; i < rows.size(); ++i) EXPECT_EQ(rows[i].e_t, again[i].e_t);
  sc.node = 12;
  EXPECT_THROW(study_error_vs_distance(s.map.edges, s.source(), shipped_icp(), sc), std::out_of_range);
}

}  // namespace
}  // namespace tnr::loc
