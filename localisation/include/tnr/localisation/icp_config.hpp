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
};
std::string_view to_string(ErrorMetric m) noexcept;

enum class RobustKernel : std::uint8_t { None, Huber, Cauchy, Tukey };
std::string_view to_string(RobustKernel k) noexcept;

struct IcpConfig {
  ErrorMetric metric = ErrorMetric::PointToPlane;
  // Seed 002 eq. (4): correspondences only between points of the same PointClass. Off: every
  // point matches every point (the "unclassified" variant). All-Unknown clouds behave the same
  // either way.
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
  double translation_epsilon_m = 1e-4;
  double rotation_epsilon_rad = 1e-4;
  // Levenberg-Marquardt damping added to the normal equations' diagonal (0 = Gauss-Newton).
  double lm_lambda = 0.0;
  // Limits that turn a run into Diverged: a final pose farther than this from the start.
  double max_translation_change_m = 10.0;
  double max_rotation_change_rad = 1.6;
  // Degenerate when the smallest eigenvalue of the normal equations over the largest is below.
  double degeneracy_ratio_min = 1e-6;
  std::size_t min_points = 20;           // fewer source or reference points: TooFewPoints
  std::size_t min_correspondences = 12;  // fewer pairs after rejection: TooFewCorrespondences

  // Normals and covariances: k nearest neighbours (reference, at build); the source normals
  // (only needed for the normal-angle filter) from neighbours within normal_radius_m.
  int normal_neighbours = 10;
  double normal_radius_m = 1.0;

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
