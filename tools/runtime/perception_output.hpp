#pragma once
// What the perception thread hands the control thread after each scan (a LatestSlot: the
// control loop always reads the newest). Plain numbers only: copied byte for byte.
#include <cstdint>

namespace tnr::runtime {

struct PerceptionOutput {
  double scan_time_s = 0;     // the scan's end, host clock (UTC s)
  double published_s = 0;     // when this was published, host clock
  bool have_pose = false;     // localised at least once since the start
  bool localised = false;     // this scan's ICP was accepted
  bool lost = false;          // the localiser's Lost state (rejected for lost_after_s)
  std::uint32_t node_index = 0, node_id = 0;
  std::uint32_t lap = 0;      // the localiser's laps round a closed route so far
  // The base's pose in the map frame at scan_time_s, and the wheel odometry's pose at that same
  // instant: the control loop moves the first by the odometry since.
  double map_x_m = 0, map_y_m = 0, map_yaw_rad = 0;
  double odom_x_m = 0, odom_y_m = 0, odom_yaw_rad = 0;
  double along_track_m = 0, cross_track_m = 0;
  double obstacle_distance_m = 1e300;  // front bumper -> nearest obstacle point ahead
  double obstacle_x_m = 0, obstacle_y_m = 0;
  std::uint64_t scans = 0, localised_scans = 0;
  double inlier_ratio = 0, residual_m = 0;  // this scan's ICP
  double scan_to_pose_max_ms = 0;           // the worst so far (this scan's: published_s - scan_time_s)
};

}  // namespace tnr::runtime
