#pragma once
// The files a simulated repeat run leaves, read back for evaluation: the simulator's
// groundtruth.csv (the base's true pose at 100 Hz) and repeat's TRAJ.csv (one row per scan).
// Shared by `tnr eval` and `tnr envelope data`. Offline: allocates freely.
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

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
};

// TRAJ.csv as `tnr repeat --out` writes it (columns found by the header's names).
bool read_traj(const std::string& file, std::vector<TrajRow>& out, std::string& error);

}  // namespace tnr::tools
