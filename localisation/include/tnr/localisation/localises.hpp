#pragma once
// LOCALISES(n_k, n_l) of seed 000 (Denis et al., Section III-A, eq. 1-8): does ICP of the scan
// z_l against the local map z_k recover the known relative pose kT_l from P disturbed starts
// regularly spaced on the surface of an (x, y, theta) ellipsoid?
//
// Each equation is one function below, named after it. Offline tool code (pruning) and the
// onboard localiser share the ICP; Localises runs the P ICPs serially or in parallel (TBB).
#include <Eigen/Geometry>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "tnr/localisation/icp.hpp"

namespace tnr::loc {

struct LocalisesConfig {
  double x_m = 1.5;          // semi-axes of the disturbance ellipsoid, eq. (1)
  double y_m = 0.75;
  double theta_rad = 0.18;
  double eps_pos_m = 0.2;    // eq. (8)
  double eps_angle_rad = 0.09;
  // A sample whose ICP keeps fewer pairs than this fails, whatever its pose (0: the seed's
  // eq. 8 alone). Repeat refuses such an ICP (teach_repeat.yaml repeat.min_inlier_ratio), so a
  // map pruned without it keeps references that repeat will not accept.
  double min_inlier_ratio = 0.0;
  int samples = 25;          // P
  int threads = 1;           // > 1: the P ICPs in parallel (TBB), one workspace per thread
  std::uint64_t seed = 1;    // the ICPs' sub-sampling; same seed, same answer, any thread count
  bool stop_at_first_failure = false;  // serial only: stop at the first failed sample
};

// One disturbance of eq. (1): planar offsets and a heading change.
struct Disturbance {
  double dx = 0, dy = 0, dtheta = 0;
};

// Eq. (1): P disturbances on the surface of the ellipsoid with semi-axes (x, y, theta),
//   dx = x cos u sin v,  dy = y sin u sin v,  dtheta = theta cos v,
// with (u_p, v_p) a Fibonacci (golden-angle) lattice: v_p = acos(1 - 2 (p + 1/2) / P),
// u_p = p * pi (3 - sqrt 5) mod 2 pi, p = 0..P-1 (equal-area spacing on the sphere; v never
// reaches 0 or pi, so no pole is duplicated). See docs/icp.md about the printed eq. (1).
std::vector<Disturbance> eq1_disturbances(const LocalisesConfig& config);
// E_p as a transform: rotation dtheta about z, translation (dx, dy, 0).
Eigen::Isometry3d disturbance_transform(const Disturbance& d) noexcept;

// Eq. (3): kT_l = kT_{k+1} (+) ... (+) {l-1}T_l, (+) the compounding operator (a (+) b = a b).
Eigen::Isometry3d eq3_compound(std::span<const Eigen::Isometry3d> consecutive) noexcept;
// The disturbed start of eq. (4): E_p (+) kT_l.
Eigen::Isometry3d disturbed_start(const Eigen::Isometry3d& E_p, const Eigen::Isometry3d& T_kl) noexcept;
// Eq. (4): M_p = ICP(...) (-) kT_l = ICP(...) kT_l^-1.
Eigen::Isometry3d eq4_error(const Eigen::Isometry3d& T_icp, const Eigen::Isometry3d& T_kl) noexcept;
// Eq. (6): e_t = |t_p|.
double eq6_translation_error(const Eigen::Isometry3d& M_p) noexcept;
// Eq. (7): e_r = acos((trace(R_p) - 1) / 2) (argument clamped to [-1, 1]).
double eq7_rotation_error(const Eigen::Isometry3d& M_p) noexcept;
// Eq. (8) for one sample: e_t < eps_pos and e_r < eps_angle.
bool eq8_sample_ok(double e_t, double e_r, const LocalisesConfig& config) noexcept;

struct LocalisesSample {
  Disturbance disturbance;
  IcpStatus status = IcpStatus::TooFewPoints;
  double e_t = 0, e_r = 0;
  double inlier_ratio = 0;
  Eigen::Vector3d t_icp = Eigen::Vector3d::Zero();  // where ICP put the scan: ICP(...).translation()
  bool ok = false;
  bool ran = false;  // false when skipped after an earlier failure (stop_at_first_failure)
};

struct LocalisesResult {
  bool localises = false;  // eq. (8) over every sample
  int icp_calls = 0;
  std::vector<LocalisesSample> samples;
  double max_e_t = 0, max_e_r = 0;
  double min_inlier_ratio = 1;  // over the samples that ran
  // Where ICP puts z_l in z_k's frame: the mean of the passing samples' translations (what
  // repeat will measure against k, free of the teach chain's drift); ok_samples 0: none passed.
  Eigen::Vector3d mean_t_icp = Eigen::Vector3d::Zero();
  int ok_samples = 0;
};

// Runs LOCALISES; construct once (workspaces for `threads` ICPs), call many times.
class Localises {
 public:
  Localises(const IcpConfig& icp, const LocalisesConfig& config);
  ~Localises();
  // z_k: the reference (built IcpTarget), z_l: the scan, T_kl: the pose of l in k (eq. 3).
  LocalisesResult run(const IcpTarget& z_k, const mapping::FeatureCloud& z_l, const Eigen::Isometry3d& T_kl);
  const LocalisesConfig& config() const noexcept { return config_; }
  const std::vector<Disturbance>& disturbances() const noexcept { return disturbances_; }

 private:
  IcpConfig icp_config_;
  LocalisesConfig config_;
  std::vector<Disturbance> disturbances_;
  std::vector<Icp> workspaces_;
};

}  // namespace tnr::loc
