#pragma once
// Seed 001, Section IV-B: zero-mean GP regression of a localisation quality y over inputs
// x = [a, d, c] (eq. 1) with the Matérn 3/2 covariance (eq. 2, matern32.hpp). Exact: one
// Cholesky factor of K + sigma_n^2 I, predictions by eq. (5)-(6), the log marginal likelihood
// by eq. (7) with its gradient for the hyperparameter search (hyperparameter_fit.hpp).
// Offline (training, prediction before a mission): allocates freely.
#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <array>
#include <optional>
#include <span>

#include "tnr/localisation/envelope/matern32.hpp"

namespace tnr::loc::envelope {

// Rows are samples; columns the appearance components, then d, then c.
struct TrainingSet {
  Eigen::MatrixXd X;
  Eigen::VectorXd y;
  std::size_t size() const noexcept { return static_cast<std::size_t>(X.rows()); }
};

struct Prediction {
  double mean = 0;      // eq. (5)
  double variance = 0;  // eq. (6), with sigma_n^2 added to K** (a new measurement's spread)
};

// Equation (7) and its gradient with respect to log theta (the search runs in log space, where
// every hyperparameter is positive by construction).
struct LogLikelihood {
  double value = 0;
  std::array<double, Theta::kSize> gradient_log{};
};

// K(X, X) + sigma_n^2 I.
Eigen::MatrixXd covariance_matrix(const Eigen::MatrixXd& X, const Theta& theta);

// Empty when K + sigma_n^2 I is not numerically positive definite.
std::optional<LogLikelihood> log_marginal_likelihood(const TrainingSet& data, const Theta& theta,
                                                     bool with_gradient = true);

class GaussianProcess {
 public:
  // Empty when K + sigma_n^2 I is not numerically positive definite.
  static std::optional<GaussianProcess> fit(TrainingSet data, const Theta& theta);

  Prediction predict(std::span<const double> x) const;
  double log_marginal_likelihood() const noexcept { return log_likelihood_; }
  const Theta& theta() const noexcept { return theta_; }
  const TrainingSet& data() const noexcept { return data_; }
  std::size_t input_size() const noexcept { return static_cast<std::size_t>(data_.X.cols()); }

 private:
  GaussianProcess() = default;
  TrainingSet data_;
  Eigen::MatrixXd Xt_;  // data_.X transposed: one sample per contiguous column
  Theta theta_;
  Eigen::LLT<Eigen::MatrixXd> llt_;
  Eigen::VectorXd alpha_;  // (K + sigma_n^2 I)^-1 y
  double log_likelihood_ = 0;
};

}  // namespace tnr::loc::envelope
