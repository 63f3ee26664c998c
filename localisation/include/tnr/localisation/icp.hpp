#pragma once
// Point-to-point / point-to-plane ICP on SE(3) (Gauss-Newton or Levenberg-Marquardt, Eigen), the
// class-aware variant of seed 002 eq. (4), Mahalanobis weighting (eq. 3), trimmed and normal-angle
// outlier rejection, robust kernels, random sub-sampling.
//
//   IcpTarget target(cfg);  target.build(reference_cloud, seed);   // once per reference
//   Icp icp(cfg);           IcpResult r = icp.align(target, source_cloud, T_init, seed);
//
// Convention: r.T_target_source maps source points into the target frame,
// p_target = T_target_source * p_source (small_gicp's T_target_source).
// align() never throws and never allocates (workspace sized by the constructor from the
// config's capacities); build() allocates (kd-trees) but never throws either.
#include <Eigen/Geometry>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string_view>

#include "tnr/localisation/icp_config.hpp"
#include "tnr/mapping/feature_cloud.hpp"

namespace tnr::loc {

enum class IcpStatus : std::uint8_t {
  Converged,              // update below the thresholds
  MaxIterations,          // still moving after max_iterations (result usable, check residual)
  TooFewPoints,           // source or reference below min_points (or the target not built)
  TooFewCorrespondences,  // fewer pairs than min_correspondences survived rejection
  Degenerate,             // normal equations (near) singular: eigenvalue ratio below the limit
  Diverged,               // non-finite, or moved beyond the configured limits from the start
  Truncated,              // (build only) more points than capacity: the rest were ignored
  Ready,                  // (build only) the target is usable
};
std::string_view to_string(IcpStatus s) noexcept;

struct IcpResult {
  IcpStatus status = IcpStatus::TooFewPoints;
  Eigen::Isometry3d T_target_source = Eigen::Isometry3d::Identity();
  int iterations = 0;
  double inlier_ratio = 0;  // pairs kept after rejection / sampled source points (last iteration)
  double residual = 0;      // RMS of the kept pairs' (unweighted) residuals, metres
  // Eigenvalues (ascending) and eigenvectors (columns) of the last normal equations J^T W J,
  // parameters ordered [tx, ty, tz, rx, ry, rz] (a left perturbation in the target frame).
  Eigen::Matrix<double, 6, 1> eigenvalues = Eigen::Matrix<double, 6, 1>::Zero();
  Eigen::Matrix<double, 6, 6> eigenvectors = Eigen::Matrix<double, 6, 6>::Identity();
  double degeneracy = 0;  // smallest / largest eigenvalue (0: degenerate, 1: isotropic)
  // Covariance of the result, sigma^2 (J^T W J)^-1 with sigma^2 the weighted residual variance,
  // same parameter order; infinite diagonal where degenerate.
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Zero();
  std::size_t correspondences = 0;  // kept pairs (last iteration)
  bool converged() const noexcept { return status == IcpStatus::Converged; }
};

// The reference cloud prepared once: sub-sampled, normals, one nanoflann kd-tree per class
// (class-aware) or one for all points.
class IcpTarget {
 public:
  explicit IcpTarget(const IcpConfig& config);
  ~IcpTarget();
  IcpTarget(IcpTarget&&) noexcept;
  IcpTarget& operator=(IcpTarget&&) noexcept;

  // Ready, Truncated (usable; capacity reached), or TooFewPoints (unusable).
  IcpStatus build(const mapping::FeatureCloud& reference, std::uint64_t seed) noexcept;
  bool ready() const noexcept;
  std::size_t size() const noexcept;  // points kept
  const IcpConfig& config() const noexcept;

  struct Impl;
  const Impl& impl() const noexcept { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
};

// The registration workspace (fixed capacity). One per thread.
class Icp {
 public:
  explicit Icp(const IcpConfig& config);
  ~Icp();
  Icp(Icp&&) noexcept;
  Icp& operator=(Icp&&) noexcept;

  // Registers `source` to `target` from `init` (T_target_source guess). The target's own config
  // decides class_aware and the metric's normals; this workspace's config the rest.
  IcpResult align(const IcpTarget& target, const mapping::FeatureCloud& source, const Eigen::Isometry3d& init,
                  std::uint64_t seed) noexcept;
  // Computes the source's neighbourhood geometry (normals, GICP covariances) once for all its
  // points; align() calls given this same cloud object (same size) then reuse it instead of
  // recomputing it for their sample (LOCALISES: P starts, one scan). The cloud must not change
  // while prepared; release_source() (or preparing another cloud) ends the reuse. No allocation.
  void prepare_source(const mapping::FeatureCloud& source) noexcept;
  void release_source() noexcept;
  const IcpConfig& config() const noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace tnr::loc
