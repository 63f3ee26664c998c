#pragma once
// The one-dimensional Kalman update of a cell's height (seed 002, Section 3, eq. 1-2).
// Kept in one small function so that the mapper and its tests use the same arithmetic.
namespace tnr::mapping {

struct HeightEstimate {
  double mean = 0;      // mu_{1:t}
  double variance = 0;  // sigma^2_{1:t}
};

// Fuses measurement z (variance r = sigma_t^2) into the estimate (mu_{1:t-1}, sigma^2_{1:t-1}):
//   eq. (1)  mu_{1:t}      = (sigma_t^2 mu_{1:t-1} + sigma^2_{1:t-1} z_t) / (sigma^2_{1:t-1} + sigma_t^2)
//   eq. (2)  sigma^2_{1:t} = (sigma^2_{1:t-1} sigma_t^2)           / (sigma^2_{1:t-1} + sigma_t^2)
// This is the product of the two Gaussians; n equal measurements of variance s give s / n.
// The first measurement of a cell has no prior: the caller starts from {z, r} instead.
constexpr HeightEstimate kalman_height_update(HeightEstimate prior, double z, double r) noexcept {
  const double sum = prior.variance + r;
  return {(r * prior.mean + prior.variance * z) / sum, prior.variance * r / sum};
}

}  // namespace tnr::mapping
