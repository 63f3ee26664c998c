#pragma once
// De-skewing a scan by odometry. The HDL-32E takes 0.1 s per revolution; at the Husky's 1 m/s
// the first and last points of a scan are seen from poses 10 cm (and at 1 rad/s, 6 deg) apart.
// Each point is moved from the sensor pose at its own time into the sensor frame at the scan's
// reference time (its end: the newest pose, the one the localiser estimates), with the
// odometry interpolated per point. Writes into caller memory; never allocates.
#include <Eigen/Geometry>
#include <cstddef>
#include <span>

#include "tnr/firmware_iface/scan.hpp"
#include "tnr/localisation/odometry_track.hpp"

namespace tnr::loc {

struct DeskewStats {
  std::size_t points = 0;        // written
  std::size_t invalid = 0;       // not finite or exactly (0,0,0): dropped
  bool extrapolated = false;     // odometry did not cover the whole scan (held at its ends)
  bool no_odometry = false;      // the track was empty: points copied unchanged
};

// `base_from_sensor`: the lidar extrinsic. `reference_time_s`: the instant the output frame
// stands for. `out` must hold scan.size() points; the first `points` entries are written.
// `stride` keeps every stride-th point (1: all); the de-skew is exact for those kept.
DeskewStats deskew_scan(const fw::Scan& scan, const OdometryTrack& odometry,
                        const Eigen::Isometry3d& base_from_sensor, double reference_time_s,
                        std::span<Eigen::Vector3f> out, std::size_t stride = 1) noexcept;

}  // namespace tnr::loc
