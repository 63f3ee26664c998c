#pragma once
// The offline pruner of seed 000 (Section III): the localisability graph with LOCALISES by ICP
// (localises.hpp, eq. 1-8), Dijkstra from the first node to the last (localisability_graph.hpp),
// and the kept nodes' edges compounded (compound_edge.hpp, eq. 3).
//
// Inputs are plain: the dense chain's edges and a CloudSource for the local maps, so the map
// store, the tests and the benchmark feed it alike.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <stop_token>
#include <vector>

#include "tnr/localisation/compound_edge.hpp"
#include "tnr/localisation/icp_config.hpp"
#include "tnr/localisation/localisability_graph.hpp"
#include "tnr/localisation/localises.hpp"
#include "tnr/localisation/node_cloud_cache.hpp"

namespace tnr::loc {

// Decides some LOCALISES pairs without ICP (the envelope's GP, seed 001, trained on other
// maps' pairs: envelope/localises_screen.hpp). Called from every worker: const and thread-safe.
class PairScreen {
 public:
  virtual ~PairScreen() = default;
  // A verdict (`predicted` set, no ICP calls) when confident; empty: run LOCALISES.
  virtual std::optional<PairVerdict> predict(std::size_t k, std::size_t l) const = 0;
};

struct PruneConfig {
  IcpConfig icp;
  // x, y, theta, eps_pos, eps_angle, samples (P), seed. Its `threads` is ignored: the pruner
  // runs each LOCALISES on one worker and parallelises over references (threads below).
  LocalisesConfig localises;
  int threads = 1;
  std::size_t max_reach = 0;  // > 0: pairs (k, l) only for l <= k + max_reach (0: no bound)
  ReachSearch reach_search = ReachSearch::Linear;  // the seed's; Gallop: see localisability_graph.hpp
  // Stop a pair at its first failed disturbance: eq. (8) is a conjunction, so the verdict is the
  // same and a failing pair costs fewer ICPs; its max e_t / e_r then cover the samples that ran.
  bool stop_at_first_failed_sample = true;
  // Optional (must outlive prune()): pairs it is confident about are not tested; a reference
  // whose pairs it all decides never builds its ICP target.
  const PairScreen* screen = nullptr;
};

// LOCALISES(n_k, n_l) by ICP: k's IcpTarget built once per reference, on its first pair that
// runs, and reused over its l; with config.screen, the pairs it decides run nothing (a
// reference whose pairs it all decides is never built). One per worker thread. `dense` and
// `clouds` must outlive it.
class LocalisesPairTester final : public PairTester {
 public:
  LocalisesPairTester(std::span<const RelativeEdge> dense, CloudSource clouds, const PruneConfig& config);
  void set_reference(std::size_t k) override;
  PairVerdict test(std::size_t l) override;

 private:
  std::span<const RelativeEdge> dense_;
  CloudSource clouds_;
  Localises localises_;
  IcpTarget target_;
  std::uint64_t seed_;
  const PairScreen* screen_;
  std::size_t k_ = 0;
  bool target_built_ = false, target_ready_ = false;
};

// The seed of node k's reference sub-sampling (so a reference is the same whichever worker
// builds it).
std::uint64_t reference_seed(std::uint64_t seed, std::size_t k) noexcept;

struct PruneResult {
  LocalisabilityGraph graph;
  std::vector<std::size_t> kept;     // ascending, first and last included
  std::vector<RelativeEdge> edges;   // between consecutive kept nodes (eq. 3)
  double seconds = 0;                // wall time of the graph and the path
};

// Prunes a dense chain of dense.size() + 1 nodes. A cancelled run (options.stop) returns the
// graph so far with graph.cancelled set and no kept nodes.
PruneResult prune(std::span<const RelativeEdge> dense, const CloudSource& clouds, const PruneConfig& config,
                  const std::function<void(const GraphProgress&)>& progress = {}, std::stop_token stop = {});

// The taught route as repeat will measure it, one stretch per kept node k: k itself, then each
// dense node l up to and including the next kept node, where LOCALISES's ICP put l from k
// (pose_k * t, t the mean of the passing samples' translations) instead of pose_l from the teach
// chain. Repeat localises against k and reads its cross-track off k's stretch; teach's chain
// drifts between k and l (the terrace: 12 cm sideways in 2.5 m, a 4 % short stretch of ICP
// odometry), and a route drawn from it is off by as much where no kept node is near. The
// stretches meet with a jump, the chain's drift between two kept nodes. An l without a passing
// tested pair (consecutive nodes linked whatever their test said; pairs the gallop inferred)
// keeps pose_l. `poses`: the dense nodes' poses in the map frame, one per node.
struct KeptRoute {
  std::vector<Eigen::Vector2d> points;  // dense nodes + kept nodes - 1 of them
  std::vector<std::size_t> spans;       // where each kept node's stretch begins (MapMetadata::taught_path_spans)
};
KeptRoute route_seen_from_kept(const PruneResult& result, std::span<const Eigen::Isometry3d> poses);

// Mean distance between consecutive listed nodes, from the dense chain's translations (the
// seed's "sum of distances between successive nodes"); 0 with fewer than two nodes.
double mean_spacing_m(std::span<const RelativeEdge> dense, std::span<const std::size_t> nodes);
// The route length from node 0 to each node (size dense.size() + 1).
std::vector<double> route_distances(std::span<const RelativeEdge> dense);

}  // namespace tnr::loc
