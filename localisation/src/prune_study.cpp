// Seed 000 Fig. 6: ICP error against distance, undisturbed, over repeated sub-samplings.
#include "tnr/localisation/prune_study.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <stdexcept>

#include "tnr/localisation/localises.hpp"
#include "tnr/localisation/prune.hpp"

namespace tnr::loc {

std::vector<StudySample> study_error_vs_distance(std::span<const RelativeEdge> dense, const CloudSource& clouds,
                                                 const IcpConfig& icp, const StudyConfig& config) {
  const std::size_t nodes = dense.size() + 1, i = config.node;
  if (i >= nodes) throw std::out_of_range("study: node " + std::to_string(i) + " not in a map of " +
                                          std::to_string(nodes) + " nodes");
  const std::size_t last = config.max_pairs > 0 ? std::min(nodes - 1, i + config.max_pairs) : nodes - 1;
  const std::size_t pairs = last - i;
  const int repeats = std::max(config.repeats, 0);
  const auto distance = route_distances(dense);
  std::vector<Eigen::Isometry3d> T_il(pairs + 1, Eigen::Isometry3d::Identity());
  {
    std::vector<Eigen::Isometry3d> chain;
    for (std::size_t l = i + 1; l <= last; ++l) {
      chain.push_back(dense[l - 1].T);
      T_il[l - i] = eq3_compound(chain);  // eq. (3)
    }
  }
  std::vector<StudySample> rows(pairs * static_cast<std::size_t>(repeats));
  const auto reference = clouds(i);
  // One repeat: a fresh sub-sampling of the reference and of every reading, E = identity.
  const auto one_repeat = [&](int r) {
    const std::uint64_t seed = reference_seed(config.seed, static_cast<std::size_t>(r));
    IcpTarget target(icp);
    target.build(*reference, seed);
    Icp aligner(icp);
    for (std::size_t l = i + 1; l <= last; ++l) {
      const auto cloud = clouds(l);
      const IcpResult res = aligner.align(target, *cloud, T_il[l - i], reference_seed(seed, l));
      const Eigen::Isometry3d M = eq4_error(res.T_target_source, T_il[l - i]);  // eq. (4)
      StudySample& s = rows[(l - i - 1) * static_cast<std::size_t>(repeats) + static_cast<std::size_t>(r)];
      s.l = l;
      s.distance_m = distance[l] - distance[i];
      s.repeat = r;
      s.status = res.status;
      s.e_t = eq6_translation_error(M);  // eq. (6)
      s.e_r = eq7_rotation_error(M);     // eq. (7)
      s.inlier_ratio = res.inlier_ratio;
      s.residual = res.residual;
    }
  };
  tbb::task_arena arena(std::max(1, config.threads));
  arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<int>(0, repeats, 1), [&](const tbb::blocked_range<int>& range) {
      for (int r = range.begin(); r != range.end(); ++r) one_repeat(r);
    });
  });
  return rows;
}

}  // namespace tnr::loc
