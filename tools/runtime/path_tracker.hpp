#pragma once
// The path tracker of the closed-loop repeat: follows the taught path (as repeat measures it:
// the current node's stretch, in the map frame the localiser reports) at a fixed lateral
// offset (kept inside each node's envelope corridor when the map has one), forward, for a
// skid-steer base commanded in (v, w).
//
// Lateral law (docs/path_tracker.md, where it is compared with pure pursuit): with e_y the
// signed offset from the reference (taught path shifted by `offset`) and e_theta the heading
// error, w = v (kappa_ref - k_y e_y - k_theta sin e_theta). Along the path this makes
// e_y'' + k_theta e_y' + k_y e_y = 0, whatever the speed; the curvature feed-forward is what
// keeps it on a bend (pure pursuit with a 1 m look-ahead cuts a 3 m radius by ~17 cm).
// Speed: the taught profile, capped by max_speed, by the lateral acceleration limit on the
// bend, and by a constant deceleration to the route's end. Pure computation: no state, no
// allocation.
#include <Eigen/Core>
#include <span>

#include "runtime/drive_config.hpp"
#include "runtime/node_corridor.hpp"
#include "runtime/speed_profile.hpp"
#include "tnr/localisation/taught_path.hpp"

namespace tnr::runtime {

struct TrackerCommand {
  double v_m_s = 0, w_rad_s = 0;
  loc::TrackCoordinates track;  // on the taught path (cross_track not offset)
  double lateral_error_m = 0;   // from the reference: cross_track - offset
  double heading_error_rad = 0;
  double curvature_per_m = 0;   // of the reference at the foot point
  double remaining_m = 0;       // to the route's end (over the laps still to drive)
  bool completed = false;       // at the end: v = w = 0
};

class PathTracker {
 public:
  // `path` must outlive the tracker.
  PathTracker(const TrackerConfig& config, const loc::TaughtPath& path, SpeedProfile profile, double offset_m);

  // The command for the base at `position` (map frame, m) heading `yaw` (rad), measured on
  // stretch `span` near along-track `along_hint`. `laps_after`: laps of a closed route still to
  // drive after this one (the end of this lap is not the route's end: no braking for it).
  TrackerCommand step(const Eigen::Vector2d& position, double yaw_rad, std::size_t span, double along_hint_m,
                      int laps_after = 0) const noexcept;

  // Keeps the offset inside each node's corridor (by the node's index = its stretch `span`),
  // `margin_m` from its edges. `corridors` must outlive the tracker; empty: the offset as given.
  void keep_inside(std::span<const NodeCorridor> corridors, double margin_m) noexcept {
    corridors_ = corridors;
    margin_m_ = margin_m;
  }
  // The offset followed on stretch `span`.
  double offset_at(std::size_t span) const noexcept {
    return span < corridors_.size() ? reference_offset(corridors_[span], offset_m_, margin_m_) : offset_m_;
  }
  double offset_m() const noexcept { return offset_m_; }
  const TrackerConfig& config() const noexcept { return config_; }

 private:
  double speed_for(double along_m, double curvature_per_m, double remaining_m, double heading_error_rad) const noexcept;

  TrackerConfig config_;
  const loc::TaughtPath& path_;
  SpeedProfile profile_;
  double offset_m_;
  std::span<const NodeCorridor> corridors_;
  double margin_m_ = 0;
};

}  // namespace tnr::runtime
