#pragma once
// What a running tnr tells `tnr status` (docs/status.md): one plain struct, published by the
// loop that owns the state (a LatestSlot: copied byte for byte, no lock) and read by the
// status server's thread, which turns it into one JSON line per request.
#include <cstdint>
#include <string_view>

namespace tnr::runtime {

enum class RunState : std::uint8_t {
  Starting,   // loading the map, opening the sources
  Teaching,   // tnr teach: mapping
  Acquiring,  // tnr repeat: not localised yet (a drive does not move)
  Repeating,  // tnr repeat: localising (and, with --drive, driving)
  Stopped,    // tnr repeat --drive: a safety stop holds (causes say which)
  Completed,  // the route's end was reached
  Finished,   // the run has ended otherwise (the process is about to exit)
};
std::string_view to_string(RunState s) noexcept;

struct RunStatus {
  RunState state = RunState::Starting;
  bool driving = false;        // --drive: the base is commanded to move
  bool localised = false;      // the last scan's ICP was accepted
  std::uint32_t causes = 0;    // stop reasons holding now (StopReason bits)
  std::uint32_t last_stop_reason = 0xffffffffu;  // StopReason of the last stop; all ones: none
  std::uint32_t node_index = 0, node_id = 0, lap = 0;
  double along_track_m = 0, cross_track_m = 0;
  double inlier_ratio = 0, residual_m = 0;
  double speed_m_s = 0, distance_m = 0;
  std::uint64_t scans = 0, localised_scans = 0, stops = 0, nodes = 0;
  double scan_to_pose_ms = 0, scan_to_pose_max_ms = 0;  // the last scan's, the worst so far
  double started_utc_s = 0, updated_utc_s = 0;
};

}  // namespace tnr::runtime
