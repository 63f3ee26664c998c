// The offline pruner (seed 000, Section III): LOCALISES by ICP over the localisability graph,
// Dijkstra, compounded edges.
#include "tnr/localisation/prune.hpp"

#include <algorithm>
#include <chrono>
#include <vector>

namespace tnr::loc {

namespace {
// splitmix64 finaliser: spreads (seed, k) into independent sub-sampling seeds.
std::uint64_t splitmix(std::uint64_t z) noexcept {
  z += 0x9E3779B97F4A7C15ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

LocalisesConfig pair_config(const PruneConfig& config) {
  LocalisesConfig c = config.localises;
  c.threads = 1;  // one worker per reference; the workers are the parallelism
  c.stop_at_first_failure = config.stop_at_first_failed_sample;
  return c;
}
}  // namespace

std::uint64_t reference_seed(std::uint64_t seed, std::size_t k) noexcept {
  return splitmix(seed ^ splitmix(static_cast<std::uint64_t>(k) + 0x5EEDull));
}

LocalisesPairTester::LocalisesPairTester(std::span<const RelativeEdge> dense, CloudSource clouds,
                                         const PruneConfig& config)
    : dense_(dense),
      clouds_(std::move(clouds)),
      localises_(config.icp, pair_config(config)),
      target_(config.icp),
      seed_(config.localises.seed),
      screen_(config.screen) {}

void LocalisesPairTester::set_reference(std::size_t k) {
  k_ = k;
  target_built_ = target_ready_ = false;
}

PairVerdict LocalisesPairTester::test(std::size_t l) {
  if (screen_)
    if (const auto predicted = screen_->predict(k_, l)) return *predicted;
  if (!target_built_) {
    const auto cloud = clouds_(k_);
    const IcpStatus s = target_.build(*cloud, reference_seed(seed_, k_));
    target_ready_ = s == IcpStatus::Ready || s == IcpStatus::Truncated;
    target_built_ = true;
  }
  PairVerdict v;
  if (!target_ready_) return v;  // a reference too sparse to localise against fails every pair
  std::vector<Eigen::Isometry3d> chain;
  chain.reserve(l - k_);
  for (std::size_t i = k_; i < l; ++i) chain.push_back(dense_[i].T);
  const Eigen::Isometry3d T_kl = eq3_compound(chain);  // eq. (3)
  const auto cloud = clouds_(l);
  const LocalisesResult r = localises_.run(target_, *cloud, T_kl);  // eq. (1)-(8)
  v.localises = r.localises;
  v.max_e_t = r.max_e_t;
  v.max_e_r = r.max_e_r;
  v.min_inlier_ratio = r.min_inlier_ratio;
  v.t_icp = r.mean_t_icp;
  v.has_t_icp = r.ok_samples > 0;
  v.icp_calls = r.icp_calls;
  return v;
}

PruneResult prune(std::span<const RelativeEdge> dense, const CloudSource& clouds, const PruneConfig& config,
                  const std::function<void(const GraphProgress&)>& progress, std::stop_token stop) {
  const auto t0 = std::chrono::steady_clock::now();
  PruneResult out;
  GraphBuildOptions options;
  options.threads = config.threads;
  options.max_reach = config.max_reach;
  options.reach_search = config.reach_search;
  options.progress = progress;
  options.stop = std::move(stop);
  const std::size_t nodes = dense.size() + 1;
  out.graph = build_localisability_graph(
      nodes, [&] { return std::make_unique<LocalisesPairTester>(dense, clouds, config); }, options);
  if (!out.graph.cancelled) {
    out.kept = fewest_nodes_path(out.graph);
    out.edges = kept_edges(dense, out.kept);
  }
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

KeptRoute route_seen_from_kept(const PruneResult& result, std::span<const Eigen::Isometry3d> poses) {
  KeptRoute route;
  const auto at = [&](std::size_t l) -> Eigen::Vector2d { return poses[l].translation().head<2>(); };
  if (result.kept.empty() || result.kept.back() >= poses.size()) {
    for (std::size_t l = 0; l < poses.size(); ++l) route.points.push_back(at(l));
    return route;
  }
  // seen[l]: l seen from the kept node it follows (or, for a kept node, from the one before).
  std::vector<std::size_t> from(poses.size(), poses.size());
  for (std::size_t i = 0; i + 1 < result.kept.size(); ++i)
    for (std::size_t l = result.kept[i] + 1; l <= result.kept[i + 1]; ++l) from[l] = result.kept[i];
  std::vector<Eigen::Vector2d> seen(poses.size());
  for (std::size_t l = 0; l < poses.size(); ++l) seen[l] = at(l);
  for (const TestedPair& p : result.graph.tested) {
    if (p.l >= poses.size() || from[p.l] != p.k || !p.verdict.localises || !p.verdict.has_t_icp) continue;
    seen[p.l] = (poses[p.k] * p.verdict.t_icp).head<2>();
  }
  for (std::size_t i = 0; i < result.kept.size(); ++i) {
    const std::size_t k = result.kept[i];
    route.spans.push_back(route.points.size());
    route.points.push_back(at(k));
    if (i + 1 < result.kept.size())
      for (std::size_t l = k + 1; l <= result.kept[i + 1]; ++l) route.points.push_back(seen[l]);
  }
  return route;
}

std::vector<double> route_distances(std::span<const RelativeEdge> dense) {
  std::vector<double> d(dense.size() + 1, 0.0);
  for (std::size_t i = 0; i < dense.size(); ++i) d[i + 1] = d[i] + dense[i].T.translation().norm();
  return d;
}

double mean_spacing_m(std::span<const RelativeEdge> dense, std::span<const std::size_t> nodes) {
  if (nodes.size() < 2) return 0;
  const auto d = route_distances(dense);
  return (d[nodes.back()] - d[nodes.front()]) / static_cast<double>(nodes.size() - 1);
}

}  // namespace tnr::loc
