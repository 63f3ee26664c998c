// The envelope's GP (seed 001, Section IV-B): the Matérn kernel of eq. (2) and its gradient,
// eq. (5)-(7) against closed forms and direct evaluations, and hyperparameter recovery.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <numbers>
#include <random>

#include "tnr/localisation/envelope/gaussian_process.hpp"
#include "tnr/localisation/envelope/hyperparameter_fit.hpp"
#include "tnr/localisation/envelope/matern32.hpp"

namespace tnr::loc::envelope {
namespace {

// Inputs with a 3-component appearance block, d and c.
TrainingSet random_inputs(std::size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> a(0, 1), d(-1, 1), c(-0.3, 0.3);
  TrainingSet s;
  s.X.resize(static_cast<Eigen::Index>(n), 5);
  for (Eigen::Index i = 0; i < s.X.rows(); ++i) s.X.row(i) << a(rng), a(rng), a(rng), d(rng), c(rng);
  s.y = Eigen::VectorXd::Zero(s.X.rows());
  return s;
}

std::span<const double> span_of(const Eigen::VectorXd& v) { return {v.data(), static_cast<std::size_t>(v.size())}; }

TEST(Matern32, IsSigmaFSquaredAtZeroDistanceAndFallsMonotonically) {
  EXPECT_DOUBLE_EQ(matern32(0.0, 2.0), 4.0);
  double last = 4.0;
  for (double tau = 0.1; tau < 5; tau += 0.1) {
    const double k = matern32(tau, 2.0);
    EXPECT_LT(k, last);
    EXPECT_GT(k, 0.0);
    last = k;
  }
  // The closed form at tau = 1: sigma_f^2 (1 + sqrt 3) e^-sqrt3.
  EXPECT_NEAR(matern32(1.0, 1.0), (1 + std::sqrt(3.0)) * std::exp(-std::sqrt(3.0)), 1e-15);
}

TEST(Matern32, TheLengthScalesWeighTheirOwnGroupOnly) {
  const Eigen::VectorXd x = (Eigen::VectorXd(5) << 0, 0, 0, 0, 0).finished();
  const Eigen::VectorXd y = (Eigen::VectorXd(5) << 1, 1, 0, 0.5, 0.2).finished();
  const GroupDistances r = group_distances(span_of(x), span_of(y));
  EXPECT_DOUBLE_EQ(r.a2, 2.0);
  EXPECT_DOUBLE_EQ(r.d2, 0.25);
  EXPECT_NEAR(r.c2, 0.04, 1e-15);
  Theta t{2.0, 0.5, 0.1, 1.0, 0.1};
  EXPECT_NEAR(weighted_distance(r, t), std::sqrt(2.0 / 4 + 0.25 / 0.25 + 0.04 / 0.01), 1e-12);
}

TEST(Matern32, ItsLogGradientMatchesFiniteDifferences) {
  const TrainingSet s = random_inputs(20, 3);
  const Theta t{0.7, 0.4, 0.15, 1.3, 0.05};
  const Eigen::MatrixXd Xt = s.X.transpose();
  for (Eigen::Index i = 1; i < 20; ++i) {
    const GroupDistances r = group_distances({Xt.col(0).data(), 5}, {Xt.col(i).data(), 5});
    const auto g = matern32_gradient_log(r, t);
    for (std::size_t p = 0; p < 4; ++p) {
      auto up = t.as_array(), down = t.as_array();
      const double h = 1e-6;
      up[p] *= std::exp(h);
      down[p] *= std::exp(-h);
      const auto k = [&](const std::array<double, 5>& v) {
        const Theta q = Theta::from_array(v);
        return matern32(weighted_distance(r, q), q.sigma_f);
      };
      EXPECT_NEAR(g[p], (k(up) - k(down)) / (2 * h), 1e-7) << "pair " << i << " parameter " << p;
    }
  }
}

TEST(GaussianProcess, OneTrainingPointGivesTheClosedForm) {
  TrainingSet s;
  s.X = (Eigen::MatrixXd(1, 3) << 0.2, 0.1, 0.0).finished();  // one appearance component
  s.y = (Eigen::VectorXd(1) << 4.0).finished();
  const Theta t{1.0, 0.5, 0.2, 2.0, 0.3};
  const auto gp = GaussianProcess::fit(s, t);
  ASSERT_TRUE(gp);
  const Eigen::VectorXd x = (Eigen::VectorXd(3) << 0.5, 0.4, 0.05).finished();
  const double tau = std::sqrt(0.09 / 1.0 + 0.09 / 0.25 + 0.0025 / 0.04);
  const double k = 4.0 * (1 + std::sqrt(3.0) * tau) * std::exp(-std::sqrt(3.0) * tau);
  const double kxx = 4.0 + 0.09;
  const Prediction p = gp->predict(span_of(x));
  EXPECT_NEAR(p.mean, k / kxx * 4.0, 1e-12);         // eq. (5)
  EXPECT_NEAR(p.variance, kxx - k * k / kxx, 1e-12);  // eq. (6)
  // Far from every training input the zero mean returns: no information, no localisation.
  const Eigen::VectorXd far = (Eigen::VectorXd(3) << 50, 20, 3).finished();
  EXPECT_NEAR(gp->predict(span_of(far)).mean, 0.0, 1e-9);
  EXPECT_NEAR(gp->predict(span_of(far)).variance, kxx, 1e-9);
}

TEST(GaussianProcess, WithLittleNoiseItInterpolatesItsTrainingData) {
  TrainingSet s = random_inputs(40, 5);
  for (Eigen::Index i = 0; i < s.X.rows(); ++i) s.y(i) = std::sin(3 * s.X(i, 3)) + s.X(i, 0);
  const auto gp = GaussianProcess::fit(s, Theta{1.0, 0.5, 0.3, 1.5, 1e-4});
  ASSERT_TRUE(gp);
  for (Eigen::Index i = 0; i < s.X.rows(); ++i) {
    const Eigen::VectorXd x = s.X.row(i).transpose();
    const Prediction p = gp->predict(span_of(x));
    EXPECT_NEAR(p.mean, s.y(i), 1e-4);
    EXPECT_LT(p.variance, 1e-6);
  }
}

TEST(GaussianProcess, Equation7MatchesADirectEvaluationAndItsGradientFiniteDifferences) {
  TrainingSet s = random_inputs(12, 7);
  std::mt19937 rng(8);
  std::normal_distribution<double> noise(0, 0.2);
  for (Eigen::Index i = 0; i < s.X.rows(); ++i) s.y(i) = 2 + s.X(i, 1) - s.X(i, 3) * s.X(i, 3) + noise(rng);
  const Theta t{0.8, 0.6, 0.2, 2.0, 0.25};
  const Eigen::MatrixXd K = covariance_matrix(s.X, t);
  const double direct = -0.5 * s.y.dot(K.inverse() * s.y) - 0.5 * std::log(K.determinant()) -
                        6.0 * std::log(2 * std::numbers::pi);
  const auto ll = log_marginal_likelihood(s, t);
  ASSERT_TRUE(ll);
  EXPECT_NEAR(ll->value, direct, 1e-10);
  EXPECT_NEAR(GaussianProcess::fit(s, t)->log_marginal_likelihood(), direct, 1e-10);
  for (std::size_t p = 0; p < Theta::kSize; ++p) {
    auto up = t.as_array(), down = t.as_array();
    const double h = 1e-6;
    up[p] *= std::exp(h);
    down[p] *= std::exp(-h);
    const double fd = (log_marginal_likelihood(s, Theta::from_array(up), false)->value -
                       log_marginal_likelihood(s, Theta::from_array(down), false)->value) / (2 * h);
    EXPECT_NEAR(ll->gradient_log[p], fd, 1e-6 * std::max(1.0, std::abs(fd))) << "parameter " << p;
  }
}

TEST(GaussianProcess, ACovarianceThatIsNotPositiveDefiniteIsRefused) {
  TrainingSet s = random_inputs(5, 9);
  s.X.row(1) = s.X.row(0);  // two identical inputs and no noise: K is singular
  EXPECT_FALSE(GaussianProcess::fit(s, Theta{1, 1, 1, 1, 0.0}));
  EXPECT_FALSE(log_marginal_likelihood(s, Theta{1, 1, 1, 1, 0.0}));
  EXPECT_TRUE(GaussianProcess::fit(s, Theta{1, 1, 1, 1, 0.1}));
}

// Data drawn from the GP itself, with known theta: the search finds it again.
TEST(HyperparameterFit, RecoversTheThetaTheDataWereDrawnWith) {
  TrainingSet s = random_inputs(400, 11);
  const Theta truth{0.6, 0.35, 0.5, 1.5, 0.1};
  const Eigen::LLT<Eigen::MatrixXd> llt(covariance_matrix(s.X, truth));
  ASSERT_EQ(llt.info(), Eigen::Success);
  std::mt19937 rng(12);
  std::normal_distribution<double> z(0, 1);
  Eigen::VectorXd w(s.X.rows());
  for (Eigen::Index i = 0; i < w.size(); ++i) w(i) = z(rng);
  s.y = llt.matrixL() * w;
  const auto fit = fit_hyperparameters(s);
  ASSERT_TRUE(fit);
  EXPECT_GE(fit->log_likelihood, log_marginal_likelihood(s, truth, false)->value);  // the optimum beats the truth
  EXPECT_NEAR(fit->theta.l_d, truth.l_d, 0.35 * truth.l_d);
  EXPECT_NEAR(fit->theta.l_a, truth.l_a, 0.5 * truth.l_a);
  EXPECT_NEAR(fit->theta.sigma_f, truth.sigma_f, 0.4 * truth.sigma_f);
  EXPECT_NEAR(fit->theta.sigma_n, truth.sigma_n, 0.3 * truth.sigma_n);
  EXPECT_GT(fit->evaluations, 10u);
  EXPECT_EQ(fit->start_optima.size(), 4u);
}

}  // namespace
}  // namespace tnr::loc::envelope
