// Loop closing's optimisation alone (localisation/loop_closing/pose_graph.hpp): a closed loop
// of N nodes 0.25 m apart whose chain drifts 0.2 deg a step, one loop link at the end, solved
// by Ceres. The peer is the same network with a loop link every 10 nodes over the last tenth
// (what a pass that meets its start over a few metres gives): its cost grows with the links.
#include <benchmark/benchmark.h>

#include <cmath>

#include "tnr/localisation/odometry_track.hpp"
#include "tnr/localisation/loop_closing/pose_graph.hpp"

namespace lc = tnr::loc::loop_closing;

namespace {

using tnr::loc::planar_pose;

struct Network {
  std::vector<Eigen::Isometry3d> chain;
  std::vector<lc::PoseLink> links;
};

// A circle of n nodes (the last back at the first), the chain dead-reckoned from biased steps.
Network circle(std::size_t n, std::size_t loop_links) {
  Network net;
  const double r = 0.25 * static_cast<double>(n) / (2 * M_PI);
  std::vector<Eigen::Isometry3d> truth;
  for (std::size_t k = 0; k <= n; ++k) {
    const double a = 2 * M_PI * static_cast<double>(k) / static_cast<double>(n);
    truth.push_back(planar_pose(r * std::sin(a), r - r * std::cos(a), a));
  }
  net.chain = {truth[0]};
  for (std::size_t k = 0; k < n; ++k) {
    lc::PoseLink l{k, k + 1, truth[k].inverse() * truth[k + 1] * planar_pose(0, 0, 0.2 * M_PI / 180),
                   Eigen::Matrix<double, 6, 6>::Identity() * 1e-4, false};
    net.links.push_back(l);
    net.chain.push_back(net.chain.back() * l.T_from_to);
  }
  for (std::size_t m = 0; m < loop_links; ++m) {
    const std::size_t j = n - 10 * m, i = 0;
    net.links.push_back({i, j, truth[i].inverse() * truth[j], Eigen::Matrix<double, 6, 6>::Identity() * 1e-6, true});
  }
  return net;
}

void run(benchmark::State& state, std::size_t loop_links) {
  const Network net = circle(static_cast<std::size_t>(state.range(0)), loop_links);
  double cost = 0;
  for (auto _ : state) {
    const lc::PoseGraphResult r = lc::optimise_pose_graph(net.chain, net.links);
    cost = r.final_cost;
    benchmark::DoNotOptimize(cost);
  }
  state.counters["final_cost"] = cost;
  state.counters["links"] = static_cast<double>(net.links.size());
}

void BM_PoseGraph_OneLoopLink(benchmark::State& state) { run(state, 1); }
void BM_PoseGraph_LoopLinksOverTheLastTenth(benchmark::State& state) {
  run(state, static_cast<std::size_t>(state.range(0)) / 100);
}

}  // namespace

// 364 nodes: the loop world's teach map; 1136: the seed's 284 m outer loop at 0.25 m.
BENCHMARK(BM_PoseGraph_OneLoopLink)->Arg(364)->Arg(1136)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PoseGraph_LoopLinksOverTheLastTenth)->Arg(364)->Arg(1136)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
