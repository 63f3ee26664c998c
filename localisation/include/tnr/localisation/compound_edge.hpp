#pragma once
// The edges of a pruned map: seed 000 eq. (3) compounds the dense edges between two kept nodes;
// the covariance is compounded to first order alongside it.
//
// Convention (the ICP's, icp.hpp): an edge is T_from_to (p_from = T p_to), its covariance is over
// a left perturbation T = exp(xi) T_mean, xi = [tx, ty, tz, rx, ry, rz] in the `from` frame. For
// T_ab T_bc with independent errors, T_ac = exp(xi_ab) T_ab exp(xi_bc) T_bc
//   = exp(xi_ab + Ad(T_ab) xi_bc) T_ac  (first order), so
//   Sigma_ac = Sigma_ab + Ad(T_ab) Sigma_bc Ad(T_ab)^T.
#include <Eigen/Geometry>
#include <cstddef>
#include <span>
#include <vector>

namespace tnr::loc {

using Covariance6 = Eigen::Matrix<double, 6, 6>;

struct RelativeEdge {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();  // T_from_to
  Covariance6 covariance = Covariance6::Zero();
};

// The SE(3) adjoint in the [t, r] order above: [[R, [t]x R], [0, R]].
Eigen::Matrix<double, 6, 6> se3_adjoint(const Eigen::Isometry3d& T) noexcept;

// Eq. (3) over a run of consecutive edges (transform via eq3_compound), covariance to first
// order. An empty run is the identity with zero covariance.
RelativeEdge compound_edges(std::span<const RelativeEdge> consecutive);

// The edges between consecutive kept nodes (kept ascending, indices into the dense chain's
// nodes; dense[i] links node i to i+1): one per kept pair, kept.size() - 1 in all.
std::vector<RelativeEdge> kept_edges(std::span<const RelativeEdge> dense, std::span<const std::size_t> kept);

}  // namespace tnr::loc
