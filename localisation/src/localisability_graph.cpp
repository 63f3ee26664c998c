// The localisability graph (seed 000, Section III-B): pairs tested in parallel over references.
#include "tnr/localisation/localisability_graph.hpp"

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <mutex>

namespace tnr::loc {

std::size_t LocalisabilityGraph::icp_calls() const noexcept {
  std::size_t n = 0;
  for (const auto& p : tested) n += static_cast<std::size_t>(p.verdict.icp_calls);
  return n;
}

std::size_t LocalisabilityGraph::pairs_run() const noexcept {
  return static_cast<std::size_t>(std::count_if(tested.begin(), tested.end(), [](const TestedPair& p) { return !p.inferred; }));
}

std::size_t LocalisabilityGraph::pairs_predicted() const noexcept {
  return static_cast<std::size_t>(
      std::count_if(tested.begin(), tested.end(), [](const TestedPair& p) { return p.verdict.predicted; }));
}

std::vector<std::pair<std::size_t, std::size_t>> LocalisabilityGraph::edges() const {
  std::vector<std::pair<std::size_t, std::size_t>> out;
  // Consecutive links first, then the tested successes beyond them; `tested` is sorted, so the
  // order (and with it Dijkstra's tie-breaking) is fixed.
  for (std::size_t i = 0; i + 1 < nodes; ++i) out.emplace_back(i, i + 1);
  for (const auto& p : tested)
    if (p.verdict.localises && p.l > p.k + 1) out.emplace_back(p.k, p.l);
  return out;
}

LocalisabilityGraph build_localisability_graph(std::size_t nodes, const PairTesterFactory& make_tester,
                                               const GraphBuildOptions& options) {
  LocalisabilityGraph graph;
  graph.nodes = nodes;
  if (nodes < 2) return graph;
  const std::size_t references = nodes - 1;  // the last node has no l > k
  // Each reference's pairs land in their own slot, so the result does not depend on which
  // worker ran which k, nor in what order.
  std::vector<std::vector<TestedPair>> per_reference(references);
  std::atomic<bool> cancelled{false};
  std::mutex progress_mutex;
  GraphProgress progress;
  progress.references_total = references;

  const auto run_reference = [&](PairTester& tester, std::size_t k) {
    auto& out = per_reference[k];
    const std::size_t last = options.max_reach > 0 ? std::min(nodes - 1, k + options.max_reach) : nodes - 1;
    bool referenced = false;
    // Runs LOCALISES(k, l); false when the build was cancelled.
    const auto run = [&](std::size_t l, PairVerdict& v) {
      if (options.stop.stop_requested()) {
        cancelled = true;
        return false;
      }
      if (!referenced) {  // built lazily: a cancelled run builds nothing more
        tester.set_reference(k);
        referenced = true;
      }
      v = tester.test(l);
      out.push_back({k, l, v});
      return true;
    };
    PairVerdict v;
    if (options.reach_search == ReachSearch::Linear) {
      for (std::size_t l = k + 1; l <= last; ++l) {
        if (!run(l, v)) return;
        if (!v.localises) break;  // the early stop: later l are not tried for this k
      }
    } else {
      // Gallop to the first failure, then bisect: `good` localises (k itself trivially),
      // `bad` does not (or lies past the last node).
      std::size_t good = k, bad = last + 1;
      for (std::size_t step = 1; good < last;) {
        const std::size_t l = std::min(k + step, last);
        if (!run(l, v)) return;
        if (!v.localises) {
          bad = l;
          break;
        }
        good = l;
        step *= 2;
      }
      while (bad <= last && bad - good > 1) {
        const std::size_t mid = good + (bad - good) / 2;
        if (!run(mid, v)) return;
        (v.localises ? good : bad) = mid;
      }
      // The pairs in (k, good] not run are inferred successes; sorted by l like a linear search.
      std::vector<bool> have(good - k + 1, false);
      for (const auto& p : out)
        if (p.l <= good) have[p.l - k] = true;
      for (std::size_t l = k + 1; l <= good; ++l)
        if (!have[l - k]) {
          PairVerdict inferred;
          inferred.localises = true;
          out.push_back({k, l, inferred, true});
        }
      std::sort(out.begin(), out.end(), [](const TestedPair& a, const TestedPair& b) { return a.l < b.l; });
    }
    std::lock_guard lock(progress_mutex);
    ++progress.references_done;
    for (const auto& p : out) progress.pairs_tested += p.inferred ? 0 : 1;
    for (const auto& p : out) progress.icp_calls += static_cast<std::size_t>(p.verdict.icp_calls);
    if (options.progress) options.progress(progress);
  };

  const int threads = std::max(1, options.threads);
  if (threads == 1) {
    auto tester = make_tester();
    for (std::size_t k = 0; k < references && !cancelled; ++k) run_reference(*tester, k);
  } else {
    tbb::enumerable_thread_specific<std::unique_ptr<PairTester>> testers([&] { return make_tester(); });
    tbb::task_arena arena(threads);
    arena.execute([&] {
      // Grain 1: references differ widely in cost (a long reach is many pairs).
      tbb::parallel_for(tbb::blocked_range<std::size_t>(0, references, 1),
                        [&](const tbb::blocked_range<std::size_t>& range) {
                          auto& tester = testers.local();
                          for (std::size_t k = range.begin(); k != range.end(); ++k) {
                            if (cancelled) return;
                            run_reference(*tester, k);
                          }
                        });
    });
  }
  graph.cancelled = cancelled;
  for (auto& v : per_reference) graph.tested.insert(graph.tested.end(), v.begin(), v.end());
  return graph;
}

}  // namespace tnr::loc
