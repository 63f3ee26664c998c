#pragma once
// A simulated repeat run read back to be judged: the simulator's groundtruth.csv (the base's
// true pose at 100 Hz), repeat's TRAJ.csv (one row per scan) and the map it localised against.
// Shared by `tnr eval` and `tnr envelope data`. Offline: allocates freely.
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "tnr/localisation/taught_path.hpp"
#include "tnr/mapping/map_store.hpp"

namespace tnr::tools {

struct GroundTruth {
  std::vector<std::array<double, 7>> rows;  // t x y z roll pitch yaw (the base)
  // The row nearest in time (clamped to the ends).
  Eigen::Isometry3d base_at(double t) const;
};

// Refuses a file without the header t,x,y,z,roll,pitch,yaw, a malformed row, or fewer than two.
bool read_ground_truth(const std::string& file, GroundTruth& out, std::string& error);

struct TrajRow {
  double t = 0;
  std::uint32_t node = 0;
  bool localised = false;
  double x = 0, y = 0, z = 0, roll = 0, pitch = 0, yaw = 0, cross_track = 0, along_track = 0;
  std::string state;
  double inlier_ratio = 0;  // the ICP's share of source points paired (0 when no ICP ran)
  Eigen::Isometry3d T_node_sensor() const;  // the estimate, relative to the row's node
};

// TRAJ.csv as `tnr repeat --out` writes it (columns found by the header's names).
bool read_traj(const std::string& file, std::vector<TrajRow>& out, std::string& error);

// What repeat estimates is the pose relative to the node; its truth is the repeat pose in the
// frame of the node's true teach pose (the map frame itself drifts with teach's odometry, as
// every teach-and-repeat map does).
struct NodeRelativeError {
  double position_m = 0;  // horizontal
  double yaw_rad = 0;     // absolute
};

// A repeat run with what judges it. Not copyable (the map reader holds the file).
struct JudgedRun {
  GroundTruth truth, teach_truth;
  std::vector<TrajRow> traj;
  mapping::MapReader map;
  Eigen::Isometry3d base_from_sensor = Eigen::Isometry3d::Identity();
  loc::TaughtPath true_path;  // the teach pass's true sensor positions

  Eigen::Isometry3d true_sensor_at(double t) const { return truth.base_at(t) * base_from_sensor; }
  // The row's true track, followed along the route row by row (time order, `along` carried
  // from the previous row) as repeat follows it: a route back past its start is nearest to the
  // wrong end there.
  loc::TrackCoordinates true_track(const TrajRow& r, double& along) const;
  NodeRelativeError relative_error(const TrajRow& r, const mapping::NodeInfo& node) const;
};

// Reads all four; the error names the file and the reason. Every row's node must be in the map.
bool open_judged_run(const std::string& traj, const std::string& map, const std::string& truth,
                     const std::string& teach_truth, JudgedRun& out, std::string& error);

}  // namespace tnr::tools
