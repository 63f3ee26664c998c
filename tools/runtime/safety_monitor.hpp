#pragma once
// The safety rules of the closed-loop repeat, judged every control period (docs/DESIGN.md
// watchdogs; each rule has its own test in tests/unit/test_safety_monitor.cpp):
//   lost          the localiser's acceptance test failing for lost_after_s (its Lost state)
//   lidar_silent  no lidar packet for lidar_silent_s
//   base_fault    the base driver's rules (feedback timeout, e-stop, controller error, bus-off)
//   off_path      farther from the taught path than the node's corridor (else the map's tolerance)
//   obstacle      a non-traversable point in the corridor within the stopping distance + margin
//   operator      Ctrl-C / SIGTERM
// A stop starts the moment any cause holds and ends only when every cause has been gone for
// resume_after_s. base_fault and operator latch: the run ends stopped (a base fault needs the
// driver's resume rules and a person; systemd or the operator restarts, never the loop).
// Fixed memory: the stop records are sized at construction.
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "runtime/drive_config.hpp"

namespace tnr::runtime {

enum class StopReason : std::uint8_t { Operator, BaseFault, LidarSilent, Lost, Obstacle, OffPath };
inline constexpr std::size_t kStopReasonCount = 6;
const char* to_string(StopReason r) noexcept;  // "lost", "lidar_silent", ... (the JSON names)
constexpr std::uint32_t bit(StopReason r) noexcept { return 1u << static_cast<unsigned>(r); }

struct StopRecord {
  double t_s = 0;            // when it started (host clock, UTC s)
  StopReason reason = StopReason::Lost;  // the first cause (by the order above when several)
  std::uint32_t causes = 0;  // every cause seen during the stop
  double duration_s = -1;    // -1 while it lasts
};

struct SafetyInputs {
  double now_s = 0;
  bool lost = false;                 // the localiser reports Lost (after having localised)
  double last_lidar_packet_s = 0;    // host clock
  bool base_fault = false;
  double cross_track_m = 0;          // from the taught path, positive left
  // The current node's corridor (its envelope, runtime/node_corridor.hpp); < 0: the map's
  // tolerance given at construction.
  double off_path_left_m = -1, off_path_right_m = -1;
  double obstacle_distance_m = 1e300;  // front bumper -> nearest obstacle point ahead
  double speed_m_s = 0;              // measured
  double planned_speed_m_s = 0;      // what the tracker would command
  bool operator_stop = false;
};

class SafetyMonitor {
 public:
  // off_path_m: the map's lateral tolerance; decel_m_s2: the base's braking (its max_a).
  SafetyMonitor(const SafetyConfig& config, double off_path_m, double decel_m_s2, std::size_t max_stops);

  // Judges one control period. True: the robot may drive now.
  bool update(const SafetyInputs& in) noexcept;

  // The causes holding at the last update.
  std::uint32_t causes() const noexcept { return causes_; }
  bool stopped() const noexcept { return stopped_; }
  // A latched stop (base fault, operator): it never resumes.
  bool latched() const noexcept { return latched_; }
  // Seconds the current stop has lasted (0 when driving).
  double stopped_for_s(double now_s) const noexcept { return stopped_ ? now_s - stop_start_s_ : 0.0; }
  std::span<const StopRecord> stops() const noexcept { return {records_.data(), count_}; }
  std::uint64_t stops_not_recorded() const noexcept { return dropped_; }
  // Obstacle closer than this stops the robot at `speed_m_s` (braking + reaction + margin).
  double stopping_distance_m(double speed_m_s) const noexcept;

 private:
  std::uint32_t judge(const SafetyInputs& in) const noexcept;

  SafetyConfig config_;
  double off_path_m_, decel_m_s2_;
  std::vector<StopRecord> records_;
  std::size_t count_ = 0;
  std::uint64_t dropped_ = 0;
  std::uint32_t causes_ = 0;
  bool stopped_ = false, latched_ = false;
  double stop_start_s_ = 0, clear_since_s_ = -1;
};

}  // namespace tnr::runtime
