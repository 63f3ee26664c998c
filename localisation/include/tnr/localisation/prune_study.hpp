#pragma once
// Seed 000 Fig. 6 (Section IV-C): how ICP's error grows with the distance between a scan and a
// local map. The local map of node i against the scans of i+1, i+2, ..., with E = identity
// (no disturbance), e_t and e_r as in eq. (6) and (7), repeated with different sub-sampling
// seeds (the seed: 50 repeats) to show the spread.
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "tnr/localisation/compound_edge.hpp"
#include "tnr/localisation/icp.hpp"
#include "tnr/localisation/node_cloud_cache.hpp"

namespace tnr::loc {

struct StudyConfig {
  std::size_t node = 0;        // i
  std::size_t max_pairs = 0;   // > 0: only l <= i + max_pairs (0: to the last node)
  int repeats = 50;
  std::uint64_t seed = 1;
  int threads = 1;             // repeats in parallel; results do not depend on it
};

struct StudySample {
  std::size_t l = 0;
  double distance_m = 0;  // along the route from i to l
  int repeat = 0;
  IcpStatus status = IcpStatus::TooFewPoints;
  double e_t = 0, e_r = 0;
  double inlier_ratio = 0;  // the ICP's own (what repeat's acceptance test reads)
  double residual = 0;
};

// Rows ordered by (l, repeat). Throws std::out_of_range when node is not a node of the chain.
std::vector<StudySample> study_error_vs_distance(std::span<const RelativeEdge> dense, const CloudSource& clouds,
                                                 const IcpConfig& icp, const StudyConfig& config);

}  // namespace tnr::loc
