// The envelope GP's costs (seed 001, docs/envelope.md): eq. (7) with its gradient (what each
// L-BFGS step of `tnr envelope train` evaluates), the whole hyperparameter search, and one
// prediction (eq. 5-6), against the training set's size n. Inputs: a 6-component appearance
// block, d and c, drawn at random; y a smooth function of them.
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>

#include "tnr/localisation/envelope/gaussian_process.hpp"
#include "tnr/localisation/envelope/hyperparameter_fit.hpp"

namespace {

using namespace tnr::loc::envelope;

TrainingSet rows(Eigen::Index n) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(0, 1), d(-1, 1);
  TrainingSet s;
  s.X.resize(n, 8);
  s.y.resize(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index k = 0; k < 6; ++k) s.X(i, k) = u(rng);
    s.X(i, 6) = d(rng);
    s.X(i, 7) = 0.2 * d(rng);
    s.y(i) = (std::abs(s.X(i, 6)) < 0.3 + 0.5 * s.X(i, 0) ? 0.95 : 0.4) + 0.02 * d(rng);
  }
  return s;
}

const Theta kTheta{0.5, 0.3, 0.2, 0.9, 0.05};

void BM_Equation7WithGradient(benchmark::State& state) {
  const TrainingSet s = rows(state.range(0));
  for (auto _ : state) benchmark::DoNotOptimize(log_marginal_likelihood(s, kTheta, true));
}
BENCHMARK(BM_Equation7WithGradient)->Arg(150)->Arg(300)->Arg(600)->Arg(1200)->Unit(benchmark::kMillisecond);

void BM_FitHyperparameters(benchmark::State& state) {
  const TrainingSet s = rows(state.range(0));
  std::size_t evaluations = 0;
  for (auto _ : state) {
    const auto fit = fit_hyperparameters(s);
    evaluations = fit ? fit->evaluations : 0;
  }
  state.counters["evaluations"] = static_cast<double>(evaluations);
}
BENCHMARK(BM_FitHyperparameters)->Arg(150)->Arg(300)->Arg(600)->Unit(benchmark::kSecond)->Iterations(1);

void BM_Predict(benchmark::State& state) {
  const auto gp = GaussianProcess::fit(rows(state.range(0)), kTheta);
  const Eigen::VectorXd x = rows(1).X.row(0).transpose();
  for (auto _ : state) benchmark::DoNotOptimize(gp->predict({x.data(), static_cast<std::size_t>(x.size())}));
}
BENCHMARK(BM_Predict)->Arg(600)->Arg(1500)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
