#pragma once
// Seed 001 (Dequaire et al.), eq. (2): the Matérn covariance with nu = 3/2 over the weighted
// distance tau = sqrt((x - x')^T M (x - x')), M = diag(l_a^-2 ..., l_d^-2, l_c^-2): one length
// scale shared by every component of the appearance descriptor a, one for the cross-track
// offset d, one for the path curvature c (eq. 1: x = [a, d, c]).
#include <array>
#include <cmath>
#include <cstddef>
#include <span>

namespace tnr::loc::envelope {

// theta = [l_a, l_d, l_c, sigma_f, sigma_n] (seed 001, Section IV-B), all > 0.
struct Theta {
  double l_a = 1, l_d = 1, l_c = 1, sigma_f = 1, sigma_n = 0.1;
  static constexpr std::size_t kSize = 5;
  std::array<double, kSize> as_array() const noexcept { return {l_a, l_d, l_c, sigma_f, sigma_n}; }
  static Theta from_array(const std::array<double, kSize>& v) noexcept { return {v[0], v[1], v[2], v[3], v[4]}; }
};

// Squared distances between two inputs, per feature group: the appearance block (all but the
// last two components), d, c.
struct GroupDistances {
  double a2 = 0, d2 = 0, c2 = 0;
};

inline GroupDistances group_distances(std::span<const double> x, std::span<const double> y) noexcept {
  GroupDistances r;
  const std::size_t na = x.size() - 2;
  for (std::size_t i = 0; i < na; ++i) r.a2 += (x[i] - y[i]) * (x[i] - y[i]);
  r.d2 = (x[na] - y[na]) * (x[na] - y[na]);
  r.c2 = (x[na + 1] - y[na + 1]) * (x[na + 1] - y[na + 1]);
  return r;
}

// The weighted l2 norm tau of eq. (2).
inline double weighted_distance(const GroupDistances& r, const Theta& t) noexcept {
  return std::sqrt(r.a2 / (t.l_a * t.l_a) + r.d2 / (t.l_d * t.l_d) + r.c2 / (t.l_c * t.l_c));
}

// Equation (2): k(x, x') = sigma_f^2 (1 + sqrt(3) tau) exp(-sqrt(3) tau).
inline double matern32(double tau, double sigma_f) noexcept {
  const double s = std::sqrt(3.0) * tau;
  return sigma_f * sigma_f * (1.0 + s) * std::exp(-s);
}

// dk / d(log theta_j) for j = l_a, l_d, l_c, sigma_f (sigma_n does not enter k). With
// dk/dtau = -3 sigma_f^2 tau exp(-sqrt(3) tau) and dtau/dl_g = -r_g^2 / (tau l_g^3), the 1/tau
// cancels: dk/dlog l_g = 3 sigma_f^2 exp(-sqrt(3) tau) r_g^2 / l_g^2, finite at tau = 0.
inline std::array<double, 4> matern32_gradient_log(const GroupDistances& r, const Theta& t) noexcept {
  const double tau = weighted_distance(r, t);
  const double e = 3.0 * t.sigma_f * t.sigma_f * std::exp(-std::sqrt(3.0) * tau);
  return {e * r.a2 / (t.l_a * t.l_a), e * r.d2 / (t.l_d * t.l_d), e * r.c2 / (t.l_c * t.l_c),
          2.0 * matern32(tau, t.sigma_f)};
}

}  // namespace tnr::loc::envelope
