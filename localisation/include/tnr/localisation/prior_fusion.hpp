#pragma once
// Fusing an ICP result with the odometry prior it started from. ICP constrains a pose only
// where the geometry does: along a bare corridor (or on an open plain) its normal equations
// are nearly singular in some directions and the solution there is noise, or worse, the pull
// of sensor-centred patterns (the rings a spinning lidar draws on the floor) towards "no
// motion". The odometry knows those directions well. The two are combined as two Gaussian
// estimates of the same 6-DoF increment, in information form (the MAP estimate):
//   delta = (Omega_icp + Omega_prior)^-1 Omega_icp delta_icp,   T = exp(delta) * T_prior,
// with Omega_icp = J^T W J / sigma^2 (sigma the ICP's residual, floored) and Omega_prior the
// inverse of the odometry increment's covariance. Where ICP is well constrained it wins; where
// it is blind the prior stays.
#include <Eigen/Geometry>

#include "tnr/localisation/icp.hpp"

namespace tnr::loc {

struct OdometryPriorModel {
  double translation_sd_m = 0.02;      // per increment, plus ...
  double translation_sd_per_m = 0.10;  // ... this share of the distance moved
  double rotation_sd_rad = 0.01;       // per increment, plus ...
  double rotation_sd_per_rad = 0.10;   // ... this share of the turn
  double residual_floor_m = 0.01;      // ICP sigma never below this (sub-cm residuals lie)
};

// `prior`: T_target_source the ICP started from; `icp`: its result (any converged one).
// Returns the fused T_target_source.
Eigen::Isometry3d fuse_with_prior(const IcpResult& icp, const Eigen::Isometry3d& prior,
                                  const Eigen::Isometry3d& increment, const OdometryPriorModel& model) noexcept;

}  // namespace tnr::loc
