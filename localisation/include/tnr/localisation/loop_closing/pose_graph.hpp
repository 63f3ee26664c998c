#pragma once
// Loop closing's network of poses (seed 002, Section 5; docs/loop_closing.md), in the usual
// pose-graph form: one 6-DoF pose per node, one link per consecutive pair and per verified
// loop pair, each the relative pose its ICP measured with that estimate's covariance; node 0
// fixed. Minimised by Ceres (sparse normal Cholesky, Levenberg-Marquardt) in place of the
// seed's Fletcher-Reeves descent; a Huber loss is an option (a wrong loop link then pulls with
// a bounded force). Offline: allocates.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstddef>
#include <vector>

namespace tnr::loc::loop_closing {

struct PoseLink {
  std::size_t from = 0, to = 0;
  Eigen::Isometry3d T_from_to = Eigen::Isometry3d::Identity();  // measured
  // (x, y, z, roll, pitch, yaw) in the `from` frame, as MapEdge keeps it.
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Identity();
  bool loop = false;  // a loop pair (not consecutive)
};

struct PoseGraphOptions {
  int max_iterations = 100;
  double huber_loss = 0;  // > 0: Huber on each link's whitened error at this scale (sigmas)
  // Added to every link's covariance diagonal (m^2, then rad^2): an ICP on good structure
  // reports millimetres, which would make its link rigid and the solve ill-conditioned.
  double min_variance_m2 = 1e-6, min_variance_rad2 = 1e-8;
};

struct PoseGraphResult {
  std::vector<Eigen::Isometry3d> poses;  // T_map_node, node 0 unchanged
  int iterations = 0;
  double initial_cost = 0, final_cost = 0;
  bool converged = false;
};

// `poses`: the initial estimate (teach's chain), one per node.
PoseGraphResult optimise_pose_graph(const std::vector<Eigen::Isometry3d>& poses, const std::vector<PoseLink>& links,
                                    const PoseGraphOptions& options = {});

}  // namespace tnr::loc::loop_closing
