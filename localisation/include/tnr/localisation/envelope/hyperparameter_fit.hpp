#pragma once
// Seed 001, Section IV-B: theta = [l_a, l_d, l_c, sigma_f, sigma_n] by maximising the log
// marginal likelihood (eq. 7) with its analytic gradient: Ceres' GradientProblemSolver (L-BFGS)
// in log theta, from several starts; the best optimum wins.
#include <cstddef>
#include <vector>

#include "tnr/localisation/envelope/gaussian_process.hpp"

namespace tnr::loc::envelope {

struct FitOptions {
  std::size_t restarts = 4;         // starts: the data's own scales, then spread about them
  std::size_t max_iterations = 200;  // L-BFGS iterations per start
  double min_length = 1e-3;          // bounds kept by clamping the result (log space is open)
  double min_noise = 1e-4;
};

struct FitResult {
  Theta theta;
  double log_likelihood = 0;           // eq. (7) at theta
  std::size_t evaluations = 0;         // eq. (7) evaluations over all starts
  std::size_t starts_converged = 0;
  std::vector<double> start_optima;    // eq. (7) reached from each start (-inf: failed)
};

// The data's scales as a first guess: median group distances for the length scales, the
// standard deviation of y for sigma_f, a tenth of it for sigma_n.
Theta initial_theta(const TrainingSet& data);

// Empty when no start reached a positive definite K.
std::optional<FitResult> fit_hyperparameters(const TrainingSet& data, const FitOptions& options = {});

}  // namespace tnr::loc::envelope
