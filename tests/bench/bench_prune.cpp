// The pruner (seed 000): LOCALISES for one pair (P = 25 ICPs, the seed's setting) and the prune
// of a dense simulated map on 2 threads. Maps come from the simulator (tests/unit/prune_sim_map.hpp):
// a node every 0.2 m, true edges, the shipped config/icp.yaml.
//
// The 300-node goal (< 2 min on 2 threads) is measured as a slice: BM_PruneSlice prunes N
// consecutive nodes; the per-reference cost is what scales (each reference's pairs end at its
// first failure, so the cost is linear in the number of nodes), and docs/BENCHMARKS.md
// extrapolates it to 300, labelled as such. BM_Prune300 runs the whole thing when asked
// (--benchmark_filter=Prune300).
#include <benchmark/benchmark.h>

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "../unit/prune_sim_map.hpp"
#include "tnr/icp_settings.hpp"
#include "tnr/localisation/prune.hpp"

namespace {

using namespace tnr;

loc::IcpConfig shipped_icp() { return tools::load_icp_settings(TNR_CONFIG_DIR "/icp.yaml").icp; }

const testing::SimDenseMap& sim_map(const std::string& world, std::size_t nodes) {
  static std::map<std::pair<std::string, std::size_t>, std::unique_ptr<testing::SimDenseMap>> cache;
  auto& slot = cache[{world, nodes}];
  if (!slot) {
    testing::SimMapOptions o;
    o.world = world;
    o.nodes = nodes;
    o.start_m = 1.0;
    slot = std::make_unique<testing::SimDenseMap>(testing::make_sim_dense_map(o));
  }
  return *slot;
}

loc::CloudSource source(const testing::SimDenseMap& m) {
  return [&m](std::size_t i) {
    return std::shared_ptr<const mapping::FeatureCloud>(&m.clouds[i], [](const mapping::FeatureCloud*) {});
  };
}

const char* kWorlds[] = {"hallway", "terrace", "forest"};

// One LOCALISES(n_k, n_{k+gap}) with all 25 samples run (no stop at a failed one).
void BM_LocalisesPair(benchmark::State& state) {
  const auto& m = sim_map(kWorlds[state.range(0)], 12);
  const std::size_t gap = static_cast<std::size_t>(state.range(1));
  loc::PruneConfig c;
  c.icp = shipped_icp();
  c.stop_at_first_failed_sample = false;
  loc::LocalisesPairTester tester(m.edges, source(m), c);
  tester.set_reference(0);
  int ok = 0, calls = 0;
  for (auto _ : state) {
    const auto v = tester.test(gap);
    ok = v.localises;
    calls = v.icp_calls;
  }
  state.SetLabel(std::string(kWorlds[state.range(0)]) + (ok ? " localises" : " fails"));
  state.counters["icp_calls"] = calls;
  // ICPs per CPU second: one LOCALISES is `calls` registrations on one thread.
  state.counters["icps_per_s"] = benchmark::Counter(static_cast<double>(calls), benchmark::Counter::kIsIterationInvariantRate);
  state.counters["source_points"] = static_cast<double>(m.clouds[gap].size());
}
BENCHMARK(BM_LocalisesPair)->ArgsProduct({{0, 1, 2}, {1, 5}})->Unit(benchmark::kMillisecond)->Iterations(3);

// The whole pipeline on N consecutive nodes, 2 threads, the seed's 25 samples.
void run_prune(benchmark::State& state, const std::string& world, std::size_t nodes,
               loc::ReachSearch search = loc::ReachSearch::Linear) {
  const auto& m = sim_map(world, nodes);
  loc::PruneConfig c;
  c.icp = shipped_icp();
  c.threads = 2;
  c.reach_search = search;
  loc::PruneResult r;
  for (auto _ : state) r = loc::prune(m.edges, source(m), c);
  state.counters["nodes"] = static_cast<double>(nodes);
  state.counters["kept"] = static_cast<double>(r.kept.size());
  state.counters["icp_calls"] = static_cast<double>(r.graph.icp_calls());
  state.counters["s_per_node"] = r.seconds / static_cast<double>(nodes);
  state.counters["s_extrapolated_300"] = r.seconds / static_cast<double>(nodes) * 300.0;
  state.counters["pairs_run"] = static_cast<double>(r.graph.pairs_run());
  state.SetLabel(world + (search == loc::ReachSearch::Gallop ? " gallop" : " linear"));
}
void BM_PruneSlice(benchmark::State& state) {
  run_prune(state, kWorlds[state.range(0)], static_cast<std::size_t>(state.range(1)));
}
BENCHMARK(BM_PruneSlice)->ArgsProduct({{0, 1, 2}, {60}})->Unit(benchmark::kSecond)->Iterations(1);
// Args: world, reach search (0 linear: the seed's, 1 gallop).
void BM_Prune300(benchmark::State& state) {
  run_prune(state, kWorlds[state.range(0)], 300, state.range(1) ? loc::ReachSearch::Gallop : loc::ReachSearch::Linear);
}
BENCHMARK(BM_Prune300)->ArgsProduct({{0, 1, 2}, {0, 1}})->Unit(benchmark::kSecond)->Iterations(1);

}  // namespace

int main(int argc, char** argv) {
  // The full 300-node runs only when named: a default benchmark pass stays short.
  std::vector<char*> args(argv, argv + argc);
  std::string filter = "--benchmark_filter=LocalisesPair|PruneSlice";
  bool has_filter = false;
  for (int i = 1; i < argc; ++i) has_filter = has_filter || std::string(argv[i]).rfind("--benchmark_filter", 0) == 0;
  if (!has_filter) args.push_back(filter.data());
  int n = static_cast<int>(args.size());
  benchmark::Initialize(&n, args.data());
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
