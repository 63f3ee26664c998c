#include "tnr/localisation/deskew.hpp"

#include <cmath>

namespace tnr::loc {

DeskewStats deskew_scan(const fw::Scan& scan, const OdometryTrack& odometry, const Eigen::Isometry3d& base_from_sensor,
                        double reference_time_s, std::span<Eigen::Vector3f> out, std::size_t stride) noexcept {
  DeskewStats st;
  if (stride == 0) stride = 1;
  const auto x = scan.x(), y = scan.y(), z = scan.z();
  const auto dt = scan.time_offset();
  const double t0 = scan.info().start_time_s;
  bool extrapolated = false;
  const auto ref = odometry.pose(reference_time_s, &extrapolated);
  st.no_odometry = !ref.has_value();
  st.extrapolated = extrapolated;
  // sensor_ref <- sensor_t = (odom <- base_ref * base <- sensor)^-1 * (odom <- base_t * base <- sensor).
  const Eigen::Isometry3d sensor_from_odom_ref =
      ref ? Eigen::Isometry3d((*ref * base_from_sensor).inverse()) : Eigen::Isometry3d::Identity();
  // Odometry moves smoothly over a scan: one interpolated pose per ~1 ms slice (about one
  // packet) is exact to well under a millimetre at the Husky's speeds and 50x cheaper.
  constexpr double kSlice_s = 0.001;
  double slice_t = -1;
  Eigen::Isometry3d M = Eigen::Isometry3d::Identity();
  Eigen::Matrix3f R = Eigen::Matrix3f::Identity();
  Eigen::Vector3f p0 = Eigen::Vector3f::Zero();
  for (std::size_t i = 0; i < scan.size() && st.points < out.size(); i += stride) {
    const Eigen::Vector3f p(x[i], y[i], z[i]);
    if (!p.allFinite() || (p.x() == 0 && p.y() == 0 && p.z() == 0)) {
      ++st.invalid;
      continue;
    }
    if (ref) {
      const double t = t0 + dt[i];
      if (slice_t < 0 || std::abs(t - slice_t) > kSlice_s) {
        slice_t = t;
        bool ex = false;
        M = sensor_from_odom_ref * (*odometry.pose(t, &ex) * base_from_sensor);
        st.extrapolated = st.extrapolated || ex;
        R = M.linear().cast<float>();
        p0 = M.translation().cast<float>();
      }
      out[st.points++] = R * p + p0;
    } else {
      out[st.points++] = p;
    }
  }
  return st;
}

}  // namespace tnr::loc
