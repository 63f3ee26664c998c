#pragma once
// Settings of the closed-loop repeat (teach_repeat.yaml `drive:`): the path tracker, the
// safety rules and the control loop. Units in the names; defaults are the shipped values.
#include <cstddef>

namespace tnr::runtime {

struct TrackerConfig {
  double max_speed_m_s = 1.0;          // --max-speed caps it further
  double min_speed_m_s = 0.2;          // the taught profile is never followed slower (a taught stop)
  double max_lateral_accel_m_s2 = 0.6; // v <= sqrt(a / |curvature|)
  double decel_m_s2 = 0.5;             // towards the route's end: v <= sqrt(2 a d)
  double end_tolerance_m = 0.15;       // the route is completed within this of its end
  // Lateral law (docs/path_tracker.md): w = v (kappa - k_y e_y - k_theta sin e_theta), in
  // path length: e_y'' + k_theta e_y' + k_y e_y = 0, critically damped for k_theta = 2 sqrt(k_y).
  double gain_lateral_per_m2 = 4.0;    // k_y: a 0.5 m offset is 96 % settled 2.5 m on
  double gain_heading_per_m = 4.0;     // k_theta = 2 sqrt(k_y)
  double direction_window_m = 0.6;     // the path's heading and curvature: over +- this
};

struct SafetyConfig {
  double lidar_silent_s = 0.2;      // no lidar packet this long: stop (docs/DESIGN.md watchdog)
  double resume_after_s = 1.0;      // a cause gone this long: resume
  double off_path_m = 0.0;          // farther from (taught path + offset) than this: stop; 0 = the map's prune y semi-axis
  double obstacle_margin_m = 0.5;   // beyond the stopping distance, from the robot's front
  // The Husky is 0.67 m wide: half, plus 5 mm: the robot's swept body. Narrow on purpose: driving 0.5 m off the
  // hallway's centre passes its wall features 6 cm off the robot's side (docs/closed_loop.md).
  double corridor_half_width_m = 0.34;
  int obstacle_min_points = 8;      // fewer in the corridor: the range-noise tail of a surface beside it
  double front_m = 0.5;             // base origin to the front bumper
  double obstacle_horizon_m = 4.0;  // how far ahead the corridor is searched
  double reaction_s = 0.15;         // scan age + one control period, at the current speed
  // A point is an obstacle between this height above its local ground and the robot's height.
  double obstacle_min_height_m = 0.15;
  // Its local ground: the scan's lowest return within this radius of it (runtime/scan_ground.hpp),
  // never higher above the robot's plane than a ground this steep would rise that far ahead (a
  // deck with no return under it is not the ground).
  double ground_radius_m = 0.3;
  double max_ground_slope_deg = 15.0;
};

struct DriveConfig {
  TrackerConfig tracker;
  SafetyConfig safety;
  double control_hz = 50.0;
  double acquire_timeout_s = 15.0;  // never localised this long after the start: the run ends, not driven
  double give_up_after_s = 60.0;    // one stop lasting this long ends the run (not completed)
  std::size_t max_stops = 256;      // stop records kept (the rest counted)
  int laps = 1;                     // a closed route driven round this many times (--laps)
};

}  // namespace tnr::runtime
