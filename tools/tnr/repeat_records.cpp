#include "tnr/repeat_records.hpp"

#include <algorithm>
#include <cstdio>
#include <fstream>

#include "tnr/cli_support.hpp"
#include "tnr/map_sources.hpp"
#include "tnr/text_fields.hpp"

namespace tnr::tools {

Eigen::Isometry3d GroundTruth::base_at(double t) const {
  auto it = std::lower_bound(rows.begin(), rows.end(), t, [](const auto& r, double v) { return r[0] < v; });
  if (it == rows.end()) it = rows.end() - 1;
  if (it != rows.begin() && it->at(0) - t > t - (it - 1)->at(0)) --it;
  const auto& r = *it;
  return extrinsic_transform({r[1], r[2], r[3], r[4], r[5], r[6]});
}

bool read_ground_truth(const std::string& file, GroundTruth& out, std::string& error) {
  std::ifstream in(file);
  if (!in) return error = "cannot read " + file, false;
  std::string line;
  std::getline(in, line);
  if (line.rfind("t,x,y,z,roll,pitch,yaw", 0) != 0) return error = file + ": not a ground-truth CSV (header t,x,y,z,roll,pitch,yaw)", false;
  while (std::getline(in, line)) {
    std::array<double, 7> r{};
    const auto f = text::split(line, ',');
    bool ok = f.size() == r.size();
    for (std::size_t i = 0; ok && i < r.size(); ++i) ok = text::parse_double(f[i], r[i]);
    if (!ok) return error = file + ": malformed row: " + line, false;
    out.rows.push_back(r);
  }
  if (out.rows.size() < 2) return error = file + ": fewer than two rows", false;
  return true;
}

Eigen::Isometry3d TrajRow::T_node_sensor() const { return extrinsic_transform({x, y, z, roll, pitch, yaw}); }

bool read_traj(const std::string& file, std::vector<TrajRow>& out, std::string& error) {
  std::ifstream in(file);
  if (!in) return error = "cannot read " + file, false;
  std::string header_line, line;
  std::getline(in, header_line);
  if (header_line.rfind("t,node,localised,x,y,z,roll,pitch,yaw,cross_track,along_track", 0) != 0)
    return error = file + ": not a TRAJ.csv from tnr repeat", false;
  const auto header = text::split(header_line, ',');
  const auto column = [&](std::string_view name) {
    return static_cast<std::size_t>(std::find(header.begin(), header.end(), name) - header.begin());
  };
  const std::size_t c_state = column("state"), c_inliers = column("inlier_ratio");
  for (std::size_t row_number = 2; std::getline(in, line); ++row_number) {
    const auto f = text::split(line, ',');
    double v[11];
    bool ok = f.size() == header.size();
    for (std::size_t i = 0; ok && i < 11; ++i) ok = text::parse_double(f[i], v[i]);
    if (!ok) return error = file + ":" + std::to_string(row_number) + ": malformed row: " + line, false;
    // Negated: a "nan" node passes no comparison; outside [0, 2^32) the cast below is undefined.
    if (!(v[1] >= 0 && v[1] < 4294967296.0))
      return error = file + ":" + std::to_string(row_number) + ": node is not a node id: " + line, false;
    TrajRow r;
    r.t = v[0];
    r.node = static_cast<std::uint32_t>(v[1]);
    r.localised = v[2] != 0;
    r.x = v[3], r.y = v[4], r.z = v[5], r.roll = v[6], r.pitch = v[7], r.yaw = v[8], r.cross_track = v[9],
    r.along_track = v[10];
    if (c_state < f.size()) r.state = f[c_state];
    if (c_inliers < f.size() && !f[c_inliers].empty() && !text::parse_double(f[c_inliers], r.inlier_ratio))
      return error = file + ":" + std::to_string(row_number) + ": inlier_ratio is not a number: " + line, false;
    out.push_back(r);
  }
  return true;
}

loc::TrackCoordinates JudgedRun::true_track(const TrajRow& r, double& along) const {
  const loc::TrackCoordinates c = true_path.locate_near(true_sensor_at(r.t).translation().head<2>(), along);
  along = c.along_track;
  return c;
}

NodeRelativeError JudgedRun::relative_error(const TrajRow& r, const mapping::NodeInfo& node) const {
  const Eigen::Isometry3d est_rel = r.T_node_sensor();
  const Eigen::Isometry3d tru_rel = (teach_truth.base_at(node.time_s) * base_from_sensor).inverse() * true_sensor_at(r.t);
  const Eigen::Matrix3d dR = tru_rel.linear().transpose() * est_rel.linear();
  return {(est_rel.translation() - tru_rel.translation()).head<2>().norm(), std::abs(std::atan2(dR(1, 0), dR(0, 0)))};
}

bool open_judged_run(const std::string& traj, const std::string& map, const std::string& truth,
                     const std::string& teach_truth, JudgedRun& out, std::string& error) {
  if (!read_ground_truth(truth, out.truth, error) || !read_ground_truth(teach_truth, out.teach_truth, error) ||
      !read_traj(traj, out.traj, error))
    return false;
  if (const mapping::MapStatus st = out.map.open(map); !st) return error = with_path(map, st.error), false;
  if (out.map.nodes().empty()) return error = map + ": no nodes", false;
  for (const TrajRow& r : out.traj)
    if (!out.map.find(r.node)) return error = traj + ": node " + std::to_string(r.node) + " is not in " + map, false;
  out.base_from_sensor.matrix() = out.map.metadata().extrinsic;
  std::vector<Eigen::Vector2d> taught;
  for (const auto& r : out.teach_truth.rows)
    taught.push_back((extrinsic_transform({r[1], r[2], r[3], r[4], r[5], r[6]}) * out.base_from_sensor).translation().head<2>());
  out.true_path = loc::TaughtPath(taught);
  return true;
}

}  // namespace tnr::tools
