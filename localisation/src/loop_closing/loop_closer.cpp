#include "tnr/localisation/loop_closing/loop_closer.hpp"

#include <algorithm>
#include <cmath>

#include "tnr/localisation/icp.hpp"

namespace tnr::loc::loop_closing {
namespace {

// Route distance of each node along the chain.
std::vector<double> route_of(const std::vector<PoseLink>& chain, std::size_t n) {
  std::vector<double> s(n, 0.0);
  for (std::size_t k = 1; k < n; ++k) s[k] = s[k - 1];
  for (const PoseLink& l : chain)
    if (l.to == l.from + 1 && l.to < n) s[l.to] = s[l.from] + l.T_from_to.translation().norm();
  for (std::size_t k = 1; k < n; ++k) s[k] = std::max(s[k], s[k - 1]);
  return s;
}

// The chain's position variance between i and j: each link's translation variance plus its
// heading variance times the lever still to go to j, sum_k t_k + yaw_k (s_j - s_{k+1})^2 over
// the links k in [i, j). Prefix sums of t, yaw, yaw s and yaw s^2 make each pair O(1).
class ChainVariance {
 public:
  ChainVariance(const std::vector<PoseLink>& chain, const std::vector<double>& s) : t_(s.size(), 0.0), y0_(t_), y1_(t_), y2_(t_) {
    std::vector<double> t(s.size(), 0.0), yaw(s.size(), 0.0);  // by the link's `from`
    for (const PoseLink& l : chain) {
      if (l.to != l.from + 1 || l.to >= s.size()) continue;
      const double tv = l.covariance(0, 0) + l.covariance(1, 1), yv = l.covariance(5, 5);
      if (std::isfinite(tv) && std::isfinite(yv)) t[l.from] = tv, yaw[l.from] = yv;
    }
    for (std::size_t k = 0; k + 1 < s.size(); ++k) {
      const double lever = s[k + 1];
      t_[k + 1] = t_[k] + t[k];
      y0_[k + 1] = y0_[k] + yaw[k];
      y1_[k + 1] = y1_[k] + yaw[k] * lever;
      y2_[k + 1] = y2_[k] + yaw[k] * lever * lever;
    }
    s_ = s;
  }
  double between(std::size_t i, std::size_t j) const {
    const double sj = s_[j];
    return (t_[j] - t_[i]) + sj * sj * (y0_[j] - y0_[i]) - 2 * sj * (y1_[j] - y1_[i]) + (y2_[j] - y2_[i]);
  }

 private:
  std::vector<double> t_, y0_, y1_, y2_, s_;
};

}  // namespace

std::vector<LoopCandidate> find_loop_candidates(const std::vector<Eigen::Isometry3d>& poses,
                                                const std::vector<PoseLink>& chain, const LoopClosingConfig& c) {
  const std::size_t n = poses.size();
  const std::vector<double> s = route_of(chain, n);
  const ChainVariance variance(chain, s);
  std::vector<LoopCandidate> all;
  for (std::size_t j = 0; j < n; ++j) {
    LoopCandidate best;
    bool found = false;
    for (std::size_t i = 0; i < j && s[j] - s[i] >= c.min_separation_m; ++i) {
      const double d = (poses[j].translation() - poses[i].translation()).norm();
      const double between = s[j] - s[i];
      const double gate = std::max(c.gate_floor_m + c.gate_drift_per_m * between,
                                   c.gate_sigmas * std::sqrt(std::max(0.0, variance.between(i, j))));
      if (d <= gate && (!found || d < best.distance_m)) best = {i, j, d, gate}, found = true;
    }
    if (found) all.push_back(best);
  }
  if (all.size() <= c.max_candidates) return all;
  std::vector<LoopCandidate> kept;  // an even stride over them
  for (std::size_t k = 0; k < c.max_candidates; ++k) kept.push_back(all[k * all.size() / c.max_candidates]);
  return kept;
}

LoopClosingResult close_loops(const std::vector<Eigen::Isometry3d>& poses, const std::vector<PoseLink>& chain,
                              const CloudSource& clouds, const IcpConfig& icp_config, const LoopClosingConfig& c) {
  LoopClosingResult out;
  out.poses = poses;
  Icp icp(icp_config);
  IcpTarget target(icp_config);
  for (int it = 0; it < std::max(1, c.outer_iterations); ++it) {
    out.loops.clear();
    out.loops_found = out.loops_refused = 0;
    out.links = chain;
    for (const LoopCandidate& cand : find_loop_candidates(out.poses, chain, c)) {
      VerifiedLoop v;
      v.candidate = cand;
      const Eigen::Isometry3d init = out.poses[cand.i].inverse() * out.poses[cand.j];
      const auto ref = clouds(cand.i), src = clouds(cand.j);
      const IcpStatus built = ref ? target.build(*ref, cand.i) : IcpStatus::TooFewPoints;
      IcpResult r;
      if (src && (built == IcpStatus::Ready || built == IcpStatus::Truncated)) r = icp.align(target, *src, init, cand.j);
      v.inlier_ratio = r.inlier_ratio;
      v.residual_m = r.residual;
      v.correction_m = (r.T_target_source.translation() - init.translation()).norm();
      if (!(r.converged() || r.status == IcpStatus::MaxIterations)) v.reason = "ICP did not converge";
      else if (r.inlier_ratio < c.min_inlier_ratio) v.reason = "inlier ratio below the acceptance test";
      else if (r.residual > c.max_residual_m) v.reason = "residual above the acceptance test";
      else if (v.correction_m > cand.gate_m) v.reason = "correction outside the gate";
      else v.accepted = true;
      if (v.accepted) {
        v.link = {cand.i, cand.j, r.T_target_source, r.covariance, true};
        out.links.push_back(v.link);
        ++out.loops_found;
      } else {
        ++out.loops_refused;
      }
      out.loops.push_back(v);
    }
    const PoseGraphResult g = optimise_pose_graph(out.poses, out.links, c.graph);
    double moved = 0;
    for (std::size_t k = 0; k < g.poses.size(); ++k)
      moved = std::max(moved, (g.poses[k].translation() - out.poses[k].translation()).norm());
    out.poses = g.poses;
    out.solver_iterations += g.iterations;
    out.final_cost = g.final_cost;
    out.outer_iterations = it + 1;
    if (moved < c.outer_tolerance_m) break;
  }
  for (std::size_t k = 0; k < poses.size(); ++k)
    out.correction_max_m = std::max(out.correction_max_m, (out.poses[k].translation() - poses[k].translation()).norm());
  return out;
}

}  // namespace tnr::loc::loop_closing
