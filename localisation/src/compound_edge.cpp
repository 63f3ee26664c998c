// Eq. (3) of seed 000 for the pruned map's edges, with the covariance compounded to first order.
#include "tnr/localisation/compound_edge.hpp"

#include <stdexcept>

#include "tnr/localisation/localises.hpp"

namespace tnr::loc {

namespace {
Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}
}  // namespace

Eigen::Matrix<double, 6, 6> se3_adjoint(const Eigen::Isometry3d& T) noexcept {
  Eigen::Matrix<double, 6, 6> A = Eigen::Matrix<double, 6, 6>::Zero();
  const Eigen::Matrix3d R = T.linear();
  A.topLeftCorner<3, 3>() = R;
  A.topRightCorner<3, 3>() = skew(T.translation()) * R;
  A.bottomRightCorner<3, 3>() = R;
  return A;
}

RelativeEdge compound_edges(std::span<const RelativeEdge> consecutive) {
  RelativeEdge out;
  std::vector<Eigen::Isometry3d> transforms;
  transforms.reserve(consecutive.size());
  // Sigma_{a,c} = Sigma_{a,b} + Ad(T_{a,b}) Sigma_{b,c} Ad(T_{a,b})^T, walking the chain.
  Eigen::Isometry3d T_prefix = Eigen::Isometry3d::Identity();
  for (const auto& e : consecutive) {
    const auto A = se3_adjoint(T_prefix);
    out.covariance += A * e.covariance * A.transpose();
    T_prefix = T_prefix * e.T;
    transforms.push_back(e.T);
  }
  out.T = eq3_compound(transforms);  // the transform is eq. (3) itself, in one place
  return out;
}

std::vector<RelativeEdge> kept_edges(std::span<const RelativeEdge> dense, std::span<const std::size_t> kept) {
  std::vector<RelativeEdge> out;
  for (std::size_t i = 0; i + 1 < kept.size(); ++i) {
    const std::size_t a = kept[i], b = kept[i + 1];
    if (b <= a || b > dense.size()) throw std::invalid_argument("kept_edges: kept nodes must ascend within the chain");
    out.push_back(compound_edges(dense.subspan(a, b - a)));
  }
  return out;
}

}  // namespace tnr::loc
