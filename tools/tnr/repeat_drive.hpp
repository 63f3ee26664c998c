#pragma once
// `tnr repeat --drive`: the closed-loop half of `tnr repeat` (cmd_repeat.cpp prepares the map,
// the settings and the localiser for both halves).
#include <cstddef>
#include <cstdio>
#include <functional>
#include <string>

#include "tnr/localisation/repeat_localiser.hpp"
#include "tnr/mapping/map_store.hpp"
#include "tnr/map_sources.hpp"

namespace tnr::tools {

struct DriveRequest {
  std::string lidar, base, out;
  std::string map;  // its path, for the service's status line
  double offset_m = 0;
  double max_speed_m_s = 0;  // 0: the config's
  double off_path_m = 0;     // 0: the config's, else the map's prune y semi-axis
  int laps = 1;              // > 1: round a closed route (the localiser's closed_route)
  bool json = false;
  std::function<bool()> stop;  // Ctrl-C / SIGTERM: the robot is stopped first, then the run ends
};

// --laps: the most a closed route's end may lie from its start.
inline constexpr double kClosedRouteGapM = 1.0;

// TRAJ.csv, one row per scan, written without allocating (both halves use it).
extern const char* const kTrajHeader;
// Formats one row into `line`; returns its length (0 if it did not fit).
std::size_t format_traj_row(const loc::RepeatStep& r, double scan_ms, char* line, std::size_t size) noexcept;

// Runs the closed loop; returns the exit code (0: route completed).
int run_repeat_drive(const DriveRequest& request, PassSettings& settings, mapping::MapReader& reader,
                     loc::RepeatLocaliser& localiser, const loc::TaughtPath& path, const Eigen::Isometry3d& base_from_sensor);

}  // namespace tnr::tools
