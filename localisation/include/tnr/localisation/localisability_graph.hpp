#pragma once
// The localisability graph of seed 000 (Section III-B) and its shortest path.
//
// Nodes are the dense map's nodes 0..m-1. For each k, LOCALISES(n_k, n_l) is tested for
// l = k+1, k+2, ... until the first failure (the seed's early stop: later l are never tried);
// each success is an edge k -> l of cost 1. Consecutive nodes are always linked (the dense map is
// assumed to localise), whatever their test said. Dijkstra from the first node to the last gives
// the fewest nodes that still localise along the route.
//
// The predicate is abstract (PairTester) so the graph logic is tested with fakes and the real
// one (LOCALISES by ICP, prune.hpp) builds each reference once per k.
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <stop_token>
#include <vector>

namespace tnr::loc {

// The outcome of one LOCALISES(n_k, n_l).
struct PairVerdict {
  bool localises = false;
  double max_e_t = 0, max_e_r = 0;  // over the samples that ran (eq. 6, 7)
  double min_inlier_ratio = 1;      // the ICPs' own, over the samples that ran
  int icp_calls = 0;
  // Where LOCALISES's ICP put l in k's frame (LocalisesResult::mean_t_icp); has_t_icp false
  // when no sample passed (or the pair was inferred, or a fake tester did not say).
  Eigen::Vector3d t_icp = Eigen::Vector3d::Zero();
  bool has_t_icp = false;
  bool predicted = false;  // not tested: a PairScreen predicted it with confidence (no ICP ran)
};

struct TestedPair {
  std::size_t k = 0, l = 0;
  PairVerdict verdict;
  bool inferred = false;  // not tested: implied by a farther success (ReachSearch::Gallop)
};

// How the pairs of a reference k are searched.
enum class ReachSearch : std::uint8_t {
  // The seed's: l = k+1, k+2, ... up to the first failure. One LOCALISES per pair in reach.
  Linear,
  // Assumes localisability is monotone along the route (if l localises from k, every l' < l
  // does): probes l = k+1, k+2, k+4, k+8, ... to the first failure, then bisects between the last
  // success and it; the pairs in between are inferred successes. O(log reach) LOCALISES per
  // reference: on open ground, where one node localises 30 ahead, 10 instead of 30. Where the
  // assumption fails (an isolated failure inside the reach) the graph has edges the seed's
  // search would not have tried.
  Gallop,
};

// One worker's predicate. The graph builder calls set_reference(k) once, then test(l) for
// increasing l > k until a failure; a worker is used by one thread at a time.
class PairTester {
 public:
  virtual ~PairTester() = default;
  virtual void set_reference(std::size_t k) = 0;
  virtual PairVerdict test(std::size_t l) = 0;
};
// Makes one tester per worker thread (each owns its ICP workspace and reference).
using PairTesterFactory = std::function<std::unique_ptr<PairTester>()>;

struct GraphProgress {
  std::size_t references_done = 0, references_total = 0;
  std::size_t pairs_tested = 0, icp_calls = 0;
};

struct GraphBuildOptions {
  int threads = 1;             // workers; results do not depend on it
  std::size_t max_reach = 0;   // > 0: test l only up to k + max_reach (0: up to the last node)
  ReachSearch reach_search = ReachSearch::Linear;
  // Called after each reference k is finished, from the worker that finished it (serialised).
  std::function<void(const GraphProgress&)> progress;
  std::stop_token stop;        // checked before every pair; a stopped build is marked cancelled
};

struct LocalisabilityGraph {
  std::size_t nodes = 0;
  std::vector<TestedPair> tested;  // every pair tried, sorted by (k, l)
  bool cancelled = false;

  std::size_t icp_calls() const noexcept;
  std::size_t pairs_run() const noexcept;  // tested, not inferred (a predicted pair counts: it was decided)
  std::size_t pairs_predicted() const noexcept;  // decided by a PairScreen, without ICP
  // The graph's edges: every consecutive pair plus every successful non-consecutive one.
  std::vector<std::pair<std::size_t, std::size_t>> edges() const;
};

// Tests the pairs: references k in parallel over `threads` workers (the pairs of one k are
// sequential because of the early stop); deterministic whatever the thread count.
LocalisabilityGraph build_localisability_graph(std::size_t nodes, const PairTesterFactory& make_tester,
                                               const GraphBuildOptions& options);

// Dijkstra (Boost.Graph, every edge cost 1) from node 0 to node m-1: the kept nodes, ascending,
// first and last included. Empty for an empty graph, {0} for one node.
std::vector<std::size_t> fewest_nodes_path(const LocalisabilityGraph& graph);

}  // namespace tnr::loc
