#include "tnr/localisation/prior_fusion.hpp"

#include <algorithm>
#include <cmath>

namespace tnr::loc {
namespace {

using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat6 = Eigen::Matrix<double, 6, 6>;

// The left-perturbation 6-vector [t, r] of a small transform D (D = exp(delta)), first order
// in the rotation, as the ICP's normal equations use it.
Vec6 log_small(const Eigen::Isometry3d& D) {
  Vec6 v;
  const Eigen::AngleAxisd aa(D.linear());
  v.head<3>() = D.translation();
  v.tail<3>() = aa.angle() * aa.axis();
  return v;
}

Eigen::Isometry3d exp_small(const Vec6& v) {
  Eigen::Isometry3d D = Eigen::Isometry3d::Identity();
  const double a = v.tail<3>().norm();
  if (a > 1e-12) D.linear() = Eigen::AngleAxisd(a, v.tail<3>() / a).toRotationMatrix();
  D.translation() = v.head<3>();
  return D;
}

}  // namespace

Eigen::Isometry3d fuse_with_prior(const IcpResult& icp, const Eigen::Isometry3d& prior, const Eigen::Isometry3d& increment,
                                  const OdometryPriorModel& m) noexcept {
  const double sigma = std::max(icp.residual, m.residual_floor_m);
  // J^T W J from its eigen decomposition (eigenvalues clamped at 0).
  const Vec6 lambda = icp.eigenvalues.cwiseMax(0.0);
  const Mat6 omega_icp = icp.eigenvectors * lambda.asDiagonal() * icp.eigenvectors.transpose() / (sigma * sigma);
  const double st = m.translation_sd_m + m.translation_sd_per_m * increment.translation().norm();
  const double sr = m.rotation_sd_rad + m.rotation_sd_per_rad * Eigen::AngleAxisd(increment.linear()).angle();
  Vec6 prior_info;
  prior_info << 1 / (st * st), 1 / (st * st), 1 / (st * st), 1 / (sr * sr), 1 / (sr * sr), 1 / (sr * sr);
  const Mat6 omega = omega_icp + Mat6(prior_info.asDiagonal());
  // T_icp = exp(d) * prior  =>  d = log(T_icp * prior^-1).
  const Vec6 d_icp = log_small(icp.T_target_source * prior.inverse());
  const Vec6 d = omega.ldlt().solve(omega_icp * d_icp);
  if (!d.allFinite()) return icp.T_target_source;
  return exp_small(d) * prior;
}

}  // namespace tnr::loc
