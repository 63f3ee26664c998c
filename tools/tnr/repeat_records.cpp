#include "tnr/repeat_records.hpp"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "tnr/map_sources.hpp"

namespace tnr::tools {
namespace {

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string cell;
  while (std::getline(ss, cell, ',')) out.push_back(cell);
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

bool to_double(const std::string& s, double& v) {
  char* end = nullptr;
  v = std::strtod(s.c_str(), &end);
  return !s.empty() && end == s.c_str() + s.size();
}

}  // namespace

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
    if (std::sscanf(line.c_str(), "%lf,%lf,%lf,%lf,%lf,%lf,%lf", &r[0], &r[1], &r[2], &r[3], &r[4], &r[5], &r[6]) != 7)
      return error = file + ": malformed row: " + line, false;
    out.rows.push_back(r);
  }
  if (out.rows.size() < 2) return error = file + ": fewer than two rows", false;
  return true;
}

bool read_traj(const std::string& file, std::vector<TrajRow>& out, std::string& error) {
  std::ifstream in(file);
  if (!in) return error = "cannot read " + file, false;
  std::string line;
  std::getline(in, line);
  if (line.rfind("t,node,localised,x,y,z,roll,pitch,yaw,cross_track,along_track", 0) != 0)
    return error = file + ": not a TRAJ.csv from tnr repeat", false;
  const std::vector<std::string> header = split(line);
  const auto column = [&](const char* name) {
    return static_cast<std::size_t>(std::find(header.begin(), header.end(), name) - header.begin());
  };
  const std::size_t c_state = column("state"), c_inliers = column("inlier_ratio");
  std::size_t row_number = 1;
  while (std::getline(in, line)) {
    ++row_number;
    const std::vector<std::string> f = split(line);
    TrajRow r;
    double v[11];
    bool ok = f.size() == header.size();
    for (std::size_t i = 0; ok && i < 11; ++i) ok = to_double(f[i], v[i]);
    if (!ok) return error = file + ":" + std::to_string(row_number) + ": malformed row: " + line, false;
    r.t = v[0];
    r.node = static_cast<std::uint32_t>(v[1]);
    r.localised = v[2] != 0;
    r.x = v[3], r.y = v[4], r.z = v[5], r.roll = v[6], r.pitch = v[7], r.yaw = v[8], r.cross_track = v[9],
    r.along_track = v[10];
    if (c_state < f.size()) r.state = f[c_state];
    if (c_inliers < f.size() && !f[c_inliers].empty() && !to_double(f[c_inliers], r.inlier_ratio))
      return error = file + ":" + std::to_string(row_number) + ": inlier_ratio is not a number: " + line, false;
    out.push_back(r);
  }
  return true;
}

}  // namespace tnr::tools
