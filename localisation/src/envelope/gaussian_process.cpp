#include "tnr/localisation/envelope/gaussian_process.hpp"

#include <cmath>
#include <numbers>

namespace tnr::loc::envelope {
namespace {

std::span<const double> column(const Eigen::MatrixXd& Xt, Eigen::Index i) {
  return {Xt.col(i).data(), static_cast<std::size_t>(Xt.rows())};
}

// Equation (7), from the Cholesky factor of K (log |K| = 2 sum log L_ii) and alpha = K^-1 y.
double equation7(const Eigen::LLT<Eigen::MatrixXd>& llt, const Eigen::VectorXd& y, const Eigen::VectorXd& alpha) {
  const double log_det = 2.0 * llt.matrixLLT().diagonal().array().log().sum();
  return -0.5 * y.dot(alpha) - 0.5 * log_det - 0.5 * static_cast<double>(y.size()) * std::log(2.0 * std::numbers::pi);
}

}  // namespace

Eigen::MatrixXd covariance_matrix(const Eigen::MatrixXd& X, const Theta& theta) {
  const Eigen::Index n = X.rows();
  const Eigen::MatrixXd Xt = X.transpose();  // columns are samples: contiguous per sample
  const auto sample = [&](Eigen::Index i) { return column(Xt, i); };
  Eigen::MatrixXd K(n, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    K(i, i) = matern32(0.0, theta.sigma_f) + theta.sigma_n * theta.sigma_n;
    for (Eigen::Index j = 0; j < i; ++j)
      K(i, j) = K(j, i) = matern32(weighted_distance(group_distances(sample(i), sample(j)), theta), theta.sigma_f);
  }
  return K;
}

std::optional<LogLikelihood> log_marginal_likelihood(const TrainingSet& data, const Theta& theta, bool with_gradient) {
  const Eigen::Index n = data.X.rows();
  const Eigen::LLT<Eigen::MatrixXd> llt(covariance_matrix(data.X, theta));
  if (llt.info() != Eigen::Success) return std::nullopt;
  const Eigen::VectorXd alpha = llt.solve(data.y);
  LogLikelihood out;
  out.value = equation7(llt, data.y, alpha);
  if (!std::isfinite(out.value)) return std::nullopt;
  if (!with_gradient) return out;
  // d(7)/dtheta_j = 1/2 tr((alpha alpha^T - K^-1) dK/dtheta_j) (Rasmussen & Williams, eq. 5.9).
  const Eigen::MatrixXd W = alpha * alpha.transpose() - llt.solve(Eigen::MatrixXd::Identity(n, n));
  const Eigen::MatrixXd Xt = data.X.transpose();
  const auto sample = [&](Eigen::Index i) { return column(Xt, i); };
  std::array<double, Theta::kSize> g{};
  for (Eigen::Index i = 0; i < n; ++i) {
    g[3] += 0.5 * W(i, i) * 2.0 * matern32(0.0, theta.sigma_f);  // dk(x, x)/dlog sigma_f
    for (Eigen::Index j = 0; j < i; ++j) {
      const auto dk = matern32_gradient_log(group_distances(sample(i), sample(j)), theta);
      for (std::size_t p = 0; p < 4; ++p) g[p] += W(i, j) * dk[p];  // both (i, j) and (j, i): 2 x 1/2
    }
  }
  g[4] = theta.sigma_n * theta.sigma_n * W.trace();  // dK/dlog sigma_n = 2 sigma_n^2 I
  out.gradient_log = g;
  return out;
}

std::optional<GaussianProcess> GaussianProcess::fit(TrainingSet data, const Theta& theta) {
  GaussianProcess gp;
  gp.llt_.compute(covariance_matrix(data.X, theta));
  if (gp.llt_.info() != Eigen::Success) return std::nullopt;
  gp.alpha_ = gp.llt_.solve(data.y);
  gp.log_likelihood_ = equation7(gp.llt_, data.y, gp.alpha_);
  gp.theta_ = theta;
  gp.Xt_ = data.X.transpose();
  gp.data_ = std::move(data);
  return gp;
}

Prediction GaussianProcess::predict(std::span<const double> x) const {
  const Eigen::Index n = data_.X.rows();
  Eigen::VectorXd k_star(n);
  for (Eigen::Index i = 0; i < n; ++i)
    k_star(i) = matern32(weighted_distance(group_distances(x, column(Xt_, i)), theta_), theta_.sigma_f);
  Prediction p;
  p.mean = k_star.dot(alpha_);                                             // Equation (5)
  const Eigen::VectorXd v = llt_.matrixL().solve(k_star);
  const double k_ss = matern32(0.0, theta_.sigma_f) + theta_.sigma_n * theta_.sigma_n;
  p.variance = std::max(k_ss - v.squaredNorm(), 0.0);                      // Equation (6)
  return p;
}

}  // namespace tnr::loc::envelope
