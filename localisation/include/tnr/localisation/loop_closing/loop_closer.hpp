#pragma once
// Loop closing of a taught map (seed 002, Section 5; docs/loop_closing.md):
//   1. candidates: node pairs (i, j) far apart along the route (min_separation) but close by
//      the current estimate: within a gate that grows with the route between them, the
//      larger of a drift allowance and 3 sigma of the chain's own uncertainty;
//   2. each verified by the class-aware ICP (seed 002 eq. 4) from the current estimate, with
//      repeat's acceptance test (inlier ratio, residual) and the correction inside the gate;
//   3. the network of every consecutive link and every verified loop link optimised
//      (pose_graph.hpp);
//   4. the seed's outer iteration: 1-3 again from the optimised poses until no pose moves by
//      more than outer_tolerance.
#include <cstddef>
#include <vector>

#include "tnr/localisation/icp_config.hpp"
#include "tnr/localisation/loop_closing/pose_graph.hpp"
#include "tnr/localisation/node_cloud_cache.hpp"

namespace tnr::loc::loop_closing {

struct LoopClosingConfig {
  double min_separation_m = 15.0;  // along the route: nearer pairs are the chain's own business
  double gate_floor_m = 1.0;       // a candidate lies within this ...
  double gate_drift_per_m = 0.03;  // ... plus this per metre of route between the two (twice 1.6 %, the worst chain drift measured)
  double gate_sigmas = 3.0;        // or this many sigmas of the chain's uncertainty between them, if larger
  std::size_t max_candidates = 200;  // tested per outer iteration, on an even stride
  double min_inlier_ratio = 0.8;   // repeat's acceptance test (teach_repeat.yaml repeat)
  double max_residual_m = 0.25;
  int outer_iterations = 5;
  double outer_tolerance_m = 0.01;
  PoseGraphOptions graph;
};

struct LoopCandidate {
  std::size_t i = 0, j = 0;  // i earlier on the route
  double distance_m = 0;     // between the current estimates
  double gate_m = 0;
};

struct VerifiedLoop {
  LoopCandidate candidate;
  bool accepted = false;
  const char* reason = "";  // why refused
  double inlier_ratio = 0, residual_m = 0, correction_m = 0;
  PoseLink link;
};

struct LoopClosingResult {
  std::vector<Eigen::Isometry3d> poses;   // optimised T_map_node
  std::vector<PoseLink> links;            // the network of the last iteration
  std::vector<VerifiedLoop> loops;        // every candidate of the last iteration
  std::size_t loops_found = 0, loops_refused = 0;  // in the last iteration
  int outer_iterations = 0, solver_iterations = 0;
  double final_cost = 0, correction_max_m = 0;  // the largest move of a node from the chain
};

// Candidates from `poses` (one per node) and the chain's links (consecutive, with covariance).
std::vector<LoopCandidate> find_loop_candidates(const std::vector<Eigen::Isometry3d>& poses,
                                                const std::vector<PoseLink>& chain, const LoopClosingConfig& config);

// `chain`: links (k, k + 1) as teach measured them. `clouds`: each node's local map, as ICP
// inputs (voxelised like the pruner's).
LoopClosingResult close_loops(const std::vector<Eigen::Isometry3d>& poses, const std::vector<PoseLink>& chain,
                              const CloudSource& clouds, const IcpConfig& icp, const LoopClosingConfig& config);

}  // namespace tnr::loc::loop_closing
