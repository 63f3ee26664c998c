#include "tnr/localisation/envelope/hyperparameter_fit.hpp"

#include <ceres/gradient_problem.h>
#include <ceres/gradient_problem_solver.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace tnr::loc::envelope {
namespace {

// The negative of eq. (7) over log theta, for Ceres to minimise.
class NegativeLogLikelihood final : public ceres::FirstOrderFunction {
 public:
  NegativeLogLikelihood(const TrainingSet& data, std::size_t& evaluations) : data_(data), evaluations_(evaluations) {}

  bool Evaluate(const double* log_theta, double* cost, double* gradient) const override {
    std::array<double, Theta::kSize> v{};
    for (std::size_t i = 0; i < Theta::kSize; ++i) v[i] = std::exp(log_theta[i]);
    ++evaluations_;
    const auto ll = log_marginal_likelihood(data_, Theta::from_array(v), gradient != nullptr);
    if (!ll) return false;  // not positive definite: Ceres backs off the step
    *cost = -ll->value;
    if (gradient)
      for (std::size_t i = 0; i < Theta::kSize; ++i) gradient[i] = -ll->gradient_log[i];
    return true;
  }
  int NumParameters() const override { return static_cast<int>(Theta::kSize); }

 private:
  const TrainingSet& data_;
  std::size_t& evaluations_;
};

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

}  // namespace

Theta initial_theta(const TrainingSet& data) {
  // Pairs on a fixed stride: enough for a median, O(n) however large the set.
  std::vector<double> a, d, c;
  const Eigen::Index n = data.X.rows();
  const Eigen::MatrixXd Xt = data.X.transpose();
  for (Eigen::Index i = 0; i + 1 < n && a.size() < 4000; i += std::max<Eigen::Index>(1, n / 2000)) {
    const Eigen::Index j = (i * 7919 + 13) % n;
    if (j == i) continue;
    const auto r = group_distances({Xt.col(i).data(), static_cast<std::size_t>(Xt.rows())},
                                   {Xt.col(j).data(), static_cast<std::size_t>(Xt.rows())});
    a.push_back(std::sqrt(r.a2));
    d.push_back(std::sqrt(r.d2));
    c.push_back(std::sqrt(r.c2));
  }
  const auto positive = [](double v, double fallback) { return v > 1e-9 ? v : fallback; };
  Theta t;
  t.l_a = positive(median(a), 1.0);
  t.l_d = positive(median(d), 0.5);
  t.l_c = positive(median(c), 0.1);
  const double mean = data.y.size() ? data.y.mean() : 0.0;
  const double sd = data.y.size() > 1 ? std::sqrt((data.y.array() - mean).square().sum() / static_cast<double>(data.y.size() - 1)) : 1.0;
  // Zero mean (the seed's choice): sigma_f spans the values themselves, not only their spread.
  t.sigma_f = positive(std::sqrt(sd * sd + mean * mean), 1.0);
  t.sigma_n = 0.1 * t.sigma_f;
  return t;
}

std::optional<FitResult> fit_hyperparameters(const TrainingSet& data, const FitOptions& options) {
  const Theta first = initial_theta(data);
  FitResult best;
  best.log_likelihood = -std::numeric_limits<double>::infinity();
  // The starts: the data's own scales, then all length scales 3x longer with a third of the
  // noise, 3x shorter, and a mix (l_a, l_c longer, l_d shorter, more noise); past four, the same
  // again with l_a and l_c spread a further factor 2 per round. Eq. (7) has local optima (a
  // long-scale, noisy one and a short-scale, exact one), and one start finds only its own.
  static constexpr double kSpread[][4] = {{1, 1, 1, 1}, {3, 3, 3, 0.3}, {1.0 / 3, 1.0 / 3, 1.0 / 3, 1}, {3, 1.0 / 3, 3, 3}};
  ceres::GradientProblem problem(new NegativeLogLikelihood(data, best.evaluations));
  for (std::size_t s = 0; s < std::max<std::size_t>(1, options.restarts); ++s) {
    const double* f = kSpread[s % std::size(kSpread)];
    const double extra = std::pow(2.0, static_cast<double>(s / std::size(kSpread)));
    std::array<double, Theta::kSize> x = {std::log(first.l_a * f[0] * extra), std::log(first.l_d * f[1]),
                                           std::log(first.l_c * f[2] / extra), std::log(first.sigma_f),
                                           std::log(first.sigma_n * f[3])};
    ceres::GradientProblemSolver::Options o;
    o.line_search_direction_type = ceres::LBFGS;
    o.max_num_iterations = static_cast<int>(options.max_iterations);
    o.logging_type = ceres::SILENT;
    ceres::GradientProblemSolver::Summary summary;
    ceres::Solve(o, problem, x.data(), &summary);
    std::array<double, Theta::kSize> v{};
    for (std::size_t i = 0; i < Theta::kSize; ++i) v[i] = std::exp(x[i]);
    v[0] = std::max(v[0], options.min_length);
    v[1] = std::max(v[1], options.min_length);
    v[2] = std::max(v[2], options.min_length);
    v[4] = std::max(v[4], options.min_noise);
    const Theta theta = Theta::from_array(v);
    const auto ll = log_marginal_likelihood(data, theta, false);
    best.start_optima.push_back(ll ? ll->value : -std::numeric_limits<double>::infinity());
    if (!ll) continue;
    if (summary.IsSolutionUsable()) ++best.starts_converged;
    if (ll->value > best.log_likelihood) {
      best.log_likelihood = ll->value;
      best.theta = theta;
    }
  }
  if (!std::isfinite(best.log_likelihood)) return std::nullopt;
  return best;
}

}  // namespace tnr::loc::envelope
