#pragma once
// Configuration of the one ICP that teach odometry, repeat localisation and the offline pruner
// share (config/icp.yaml, loaded by tools/tnr/icp_settings). Plain data: no I/O here.
#include <cstddef>
#include <cstdint>
#include <string_view>

namespace tnr::loc {

enum class ErrorMetric : std::uint8_t {
  PointToPoint,  // |T p - q|^2 (seed 002 eq. 3 with Sigma = I, or Mahalanobis when enabled)
  PointToPlane,  // (n_q . (T p - q))^2, n_q the reference normal
  // GICP (Segal et al. 2009) with small_gicp's plane regularisation:
  // (T p - q)^T (C_q + R C_p R^T)^-1 (T p - q), C the per-point plane-regularised covariances.
  Gicp,
};
std::string_view to_string(ErrorMetric m) noexcept;

enum class RobustKernel : std::uint8_t { None, Huber, Cauchy, Tukey };
std::string_view to_string(RobustKernel k) noexcept;

// How the neighbourhood of a point (its normal, its GICP covariance) is chosen.
enum class NormalMethod : std::uint8_t {
  Radius,  // every point within normal_radius_m, spread and flatness checked
  Knn,     // the normal_neighbours nearest within normal_radius_m (default; GICP's estimate)
};
std::string_view to_string(NormalMethod m) noexcept;

struct IcpConfig {
  ErrorMetric metric = ErrorMetric::PointToPlane;
  // Seed 002 eq. (4): correspondences restricted by PointClass. Off: every point matches every
  // point (the "unclassified" variant). Single-scan classes are not consistent between
  // viewpoints (a wall cell is Vertical from one pose, Above or Unknown from another), so the
  // rule is: Unknown and Above source points match any target point; Traversable matches
  // Traversable; Vertical, Gap and Edge match their own class or an Unknown/Above target point.
  // All-Unknown clouds behave the same either way.
  bool class_aware = false;

  // Random sub-sampling (Bernoulli, deterministic for the seed given to build()/align()):
  // the fraction of reading (source) points used per align, of reference points kept at build.
  double reading_fraction = 1.0;
  double reference_fraction = 1.0;

  // Outlier rejection.
  double trim_ratio = 1.0;                  // keep this fraction of the closest pairs (1 = all)
  double max_normal_angle_rad = 3.2;        // reject pairs whose normals differ more (>= pi: off)
  double max_correspondence_distance_m = 1.0;  // reject pairs farther apart
  RobustKernel kernel = RobustKernel::None;
  double kernel_scale_m = 0.2;              // the kernel's scale on the residual

  // Iterations and convergence: stop when the update is below both thresholds.
  int max_iterations = 40;
  double translation_epsilon_m = 1e-3;
  double rotation_epsilon_rad = 1e-3;
  // Coarse to fine: while the updates are large (above coarse_switch_m or coarse_switch_rad),
  // iterate on every coarse_stride-th sampled point only, then on all of them; convergence is
  // only declared on all of them, so the answer is the fine one. Far starts (LOCALISES'
  // disturbances, a poor prior) spend most iterations coarse. Off (1) for fewer than
  // coarse_min_points sampled points, and in the seed000 preset.
  int coarse_stride = 8;
  std::size_t coarse_min_points = 2000;
  double coarse_switch_m = 0.01;
  double coarse_switch_rad = 0.002;
  // Levenberg-Marquardt damping added to the normal equations' diagonal (0 = Gauss-Newton).
  double lm_lambda = 0.0;
  // Limits that turn a run into Diverged: a final pose farther than this from the start.
  double max_translation_change_m = 10.0;
  double max_rotation_change_rad = 1.6;
  // Degenerate when the smallest eigenvalue of the normal equations over the largest is below.
  double degeneracy_ratio_min = 1e-6;
  std::size_t min_points = 20;           // fewer source or reference points: TooFewPoints
  std::size_t min_correspondences = 12;  // fewer pairs after rejection: TooFewCorrespondences

  // Normals and covariances of reference points (at build) and source points (per align, or
  // once with Icp::prepare_source): all neighbours within normal_radius_m (Radius) or the
  // normal_neighbours nearest (Knn). With Radius a neighbourhood counts only with at least
  // normal_min_points points, spread in two directions (middle / largest covariance eigenvalue
  // >= normal_min_spread: a single lidar ring is a line) and, for a normal, flat (smallest /
  // middle <= normal_max_flatness). Points without a usable neighbourhood do not take part in
  // the point-to-plane or GICP terms.
  NormalMethod normal_method = NormalMethod::Knn;
  int normal_neighbours = 10;
  double normal_radius_m = 1.0;
  int normal_min_points = 6;
  double normal_min_spread = 0.05;
  double normal_max_flatness = 0.3;

  // Mahalanobis weighting (seed 002 eq. 3): each pair weighted by the inverse of its residual's
  // covariance, from an isotropic sensor noise plus the point's height variance (FeatureCloud).
  bool mahalanobis = false;
  double point_noise_m = 0.03;

  // Fixed capacities (workspaces are sized once from these).
  std::size_t max_source_points = 140000;
  std::size_t max_target_points = 140000;

  std::uint64_t seed = 1;  // default seed of the callers that do not pass one
};

// Seed 000's configuration (libpointmatcher, Section IV): point-to-plane, random sub-sampling of
// 15 % of the reading and 25 % of the reference, trimmed distance filter keeping 90 %, surface
// normal outlier filter at 0.79 rad, 40 iterations.
IcpConfig seed000_preset() noexcept;

}  // namespace tnr::loc
