// LOCALISES (seed 000, Denis et al., Section III-A, eq. 1-8).
#include "tnr/localisation/localises.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "icp_internal.hpp"

namespace tnr::loc {

// Eq. (1). The printed parameterisation (dx = x cos u sin v, dy = y cos u cos v, dtheta = theta
// cos v) does not satisfy (dx/x)^2 + (dy/y)^2 + (dtheta/theta)^2 = 1; we use the standard
// ellipsoid surface the text describes, with u, v on a Fibonacci lattice (equal area).
std::vector<Disturbance> eq1_disturbances(const LocalisesConfig& config) {
  const int P = std::max(config.samples, 0);
  std::vector<Disturbance> out;
  out.reserve(static_cast<std::size_t>(P));
  const double golden = std::numbers::pi * (3.0 - std::sqrt(5.0));
  for (int p = 0; p < P; ++p) {
    const double v = std::acos(1.0 - 2.0 * (p + 0.5) / P);
    const double u = std::fmod(p * golden, 2.0 * std::numbers::pi);
    out.push_back({config.x_m * std::cos(u) * std::sin(v), config.y_m * std::sin(u) * std::sin(v),
                   config.theta_rad * std::cos(v)});
  }
  return out;
}

Eigen::Isometry3d disturbance_transform(const Disturbance& d) noexcept {
  Eigen::Isometry3d E = Eigen::Isometry3d::Identity();
  E.linear() = Eigen::AngleAxisd(d.dtheta, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  E.translation() = Eigen::Vector3d(d.dx, d.dy, 0.0);
  return E;
}

// Eq. (3).
Eigen::Isometry3d eq3_compound(std::span<const Eigen::Isometry3d> consecutive) noexcept {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  for (const auto& step : consecutive) T = T * step;
  return T;
}

Eigen::Isometry3d disturbed_start(const Eigen::Isometry3d& E_p, const Eigen::Isometry3d& T_kl) noexcept {
  return E_p * T_kl;
}

// Eq. (4).
Eigen::Isometry3d eq4_error(const Eigen::Isometry3d& T_icp, const Eigen::Isometry3d& T_kl) noexcept {
  return T_icp * T_kl.inverse();
}

// Eq. (6).
double eq6_translation_error(const Eigen::Isometry3d& M_p) noexcept { return M_p.translation().norm(); }

// Eq. (7).
double eq7_rotation_error(const Eigen::Isometry3d& M_p) noexcept {
  const double c = (M_p.linear().trace() - 1.0) / 2.0;
  return std::acos(std::clamp(c, -1.0, 1.0));
}

// Eq. (8), one sample.
bool eq8_sample_ok(double e_t, double e_r, const LocalisesConfig& config) noexcept {
  return e_t < config.eps_pos_m && e_r < config.eps_angle_rad;
}

Localises::Localises(const IcpConfig& icp, const LocalisesConfig& config)
    : icp_config_(icp), config_(config), disturbances_(eq1_disturbances(config)) {
  const int n = std::max(1, config.threads);
  workspaces_.reserve(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) workspaces_.emplace_back(icp);
}
Localises::~Localises() = default;

LocalisesResult Localises::run(const IcpTarget& z_k, const mapping::FeatureCloud& z_l, const Eigen::Isometry3d& T_kl) {
  LocalisesResult out;
  const std::size_t P = disturbances_.size();
  out.samples.resize(P);
  // The P runs share one scan: its normals / covariances are computed once per workspace.
  for (auto& w : workspaces_) w.prepare_source(z_l);
  const auto one = [&](std::size_t p, Icp& icp) {
    LocalisesSample& s = out.samples[p];
    s.disturbance = disturbances_[p];
    const Eigen::Isometry3d init = disturbed_start(disturbance_transform(s.disturbance), T_kl);
    const IcpResult r = icp.align(z_k, z_l, init, detail::mix_seed(config_.seed, p));
    const Eigen::Isometry3d M = eq4_error(r.T_target_source, T_kl);
    s.status = r.status;
    s.e_t = eq6_translation_error(M);
    s.e_r = eq7_rotation_error(M);
    s.inlier_ratio = r.inlier_ratio;
    s.t_icp = r.T_target_source.translation();
    // A run that stopped without a usable answer fails the sample whatever its pose.
    const bool usable = r.status == IcpStatus::Converged || r.status == IcpStatus::MaxIterations;
    s.ok = usable && eq8_sample_ok(s.e_t, s.e_r, config_) && s.inlier_ratio >= config_.min_inlier_ratio;
    s.ran = true;
  };
  if (config_.threads <= 1 || P <= 1) {
    for (std::size_t p = 0; p < P; ++p) {
      one(p, workspaces_[0]);
      if (config_.stop_at_first_failure && !out.samples[p].ok) break;
    }
  } else {
    tbb::task_arena arena(config_.threads);
    arena.execute([&] {
      tbb::parallel_for(tbb::blocked_range<std::size_t>(0, P, 1), [&](const tbb::blocked_range<std::size_t>& range) {
        const int slot = tbb::this_task_arena::current_thread_index();
        Icp& icp = workspaces_[static_cast<std::size_t>(std::clamp(slot, 0, config_.threads - 1))];
        for (std::size_t p = range.begin(); p != range.end(); ++p) one(p, icp);
      });
    });
  }
  for (auto& w : workspaces_) w.release_source();
  out.localises = P > 0;
  for (const auto& s : out.samples) {
    if (!s.ran) {
      out.localises = false;
      continue;
    }
    ++out.icp_calls;
    out.localises = out.localises && s.ok;
    out.max_e_t = std::max(out.max_e_t, s.e_t);
    out.max_e_r = std::max(out.max_e_r, s.e_r);
    out.min_inlier_ratio = std::min(out.min_inlier_ratio, s.inlier_ratio);
    if (s.ok) {
      out.mean_t_icp += s.t_icp;
      ++out.ok_samples;
    }
  }
  if (out.ok_samples > 0) out.mean_t_icp /= out.ok_samples;
  return out;
}

}  // namespace tnr::loc
