#include "tnr/localisation/loop_closing/pose_graph.hpp"

#include <ceres/ceres.h>

#include <algorithm>
#include <cmath>

namespace tnr::loc::loop_closing {
namespace {

// The error of one link: the measured T_ij against T_i^-1 T_j, as the translation difference
// in i's frame and twice the vector part of the rotation difference (small-angle roll, pitch,
// yaw), whitened by the link's square-root information.
struct LinkError {
  Eigen::Vector3d t_ij;
  Eigen::Quaterniond q_ij;
  Eigen::Matrix<double, 6, 6> sqrt_information;

  template <class T>
  bool operator()(const T* p_i, const T* q_i, const T* p_j, const T* q_j, T* residual) const {
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> pi(p_i), pj(p_j);
    const Eigen::Map<const Eigen::Quaternion<T>> qi(q_i), qj(q_j);
    const Eigen::Quaternion<T> qi_inv = qi.conjugate();
    const Eigen::Matrix<T, 3, 1> t_est = qi_inv * (pj - pi);
    const Eigen::Quaternion<T> q_err = q_ij.template cast<T>().conjugate() * (qi_inv * qj);
    Eigen::Matrix<T, 6, 1> e;
    e.template head<3>() = t_est - t_ij.template cast<T>();
    e.template tail<3>() = T(2.0) * q_err.vec();
    Eigen::Map<Eigen::Matrix<T, 6, 1>> r(residual);
    r = sqrt_information.template cast<T>() * e;
    return true;
  }
};

Eigen::Matrix<double, 6, 6> sqrt_information_of(Eigen::Matrix<double, 6, 6> cov, const PoseGraphOptions& o) {
  for (int k = 0; k < 6; ++k) {
    if (!std::isfinite(cov(k, k))) {  // degenerate along this axis: no information there
      cov.row(k).setZero();
      cov.col(k).setZero();
      cov(k, k) = 1e6;
    }
    cov(k, k) += k < 3 ? o.min_variance_m2 : o.min_variance_rad2;
  }
  cov = 0.5 * (cov + cov.transpose()).eval();
  const Eigen::LLT<Eigen::Matrix<double, 6, 6>> llt(cov.inverse());
  return llt.matrixU();  // U^T U = information: |U e|^2 = e^T Info e
}

}  // namespace

PoseGraphResult optimise_pose_graph(const std::vector<Eigen::Isometry3d>& poses, const std::vector<PoseLink>& links,
                                    const PoseGraphOptions& options) {
  PoseGraphResult out;
  const std::size_t n = poses.size();
  std::vector<Eigen::Vector3d> p(n);
  std::vector<Eigen::Quaterniond> q(n);
  for (std::size_t i = 0; i < n; ++i) {
    p[i] = poses[i].translation();
    q[i] = Eigen::Quaterniond(poses[i].linear()).normalized();
  }
  ceres::Problem problem;
  for (const PoseLink& l : links) {
    if (l.from >= n || l.to >= n || l.from == l.to) continue;
    auto* cost = new ceres::AutoDiffCostFunction<LinkError, 6, 3, 4, 3, 4>(
        new LinkError{l.T_from_to.translation(), Eigen::Quaterniond(l.T_from_to.linear()).normalized(),
                      sqrt_information_of(l.covariance, options)});
    ceres::LossFunction* loss = options.huber_loss > 0 ? new ceres::HuberLoss(options.huber_loss) : nullptr;
    problem.AddResidualBlock(cost, loss, p[l.from].data(), q[l.from].coeffs().data(), p[l.to].data(), q[l.to].coeffs().data());
  }
  for (std::size_t i = 0; i < n; ++i)
    if (problem.HasParameterBlock(q[i].coeffs().data())) problem.SetManifold(q[i].coeffs().data(), new ceres::EigenQuaternionManifold);
  if (n > 0 && problem.HasParameterBlock(p[0].data())) {  // node 0 fixed: the map frame
    problem.SetParameterBlockConstant(p[0].data());
    problem.SetParameterBlockConstant(q[0].coeffs().data());
  }
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  so.max_num_iterations = options.max_iterations;
  so.num_threads = 1;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  out.iterations = static_cast<int>(summary.iterations.size());
  out.initial_cost = summary.initial_cost;
  out.final_cost = summary.final_cost;
  out.converged = summary.termination_type == ceres::CONVERGENCE;
  out.poses.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    out.poses[i] = Eigen::Isometry3d::Identity();
    out.poses[i].linear() = q[i].normalized().toRotationMatrix();
    out.poses[i].translation() = p[i];
  }
  return out;
}

}  // namespace tnr::loc::loop_closing
