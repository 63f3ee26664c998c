#pragma once
// The text and file helpers the cloud readers share (cloud_files.cpp, cloud_pcap_scan.cpp,
// transform_file.cpp): the whole file read at once, one point added or counted invalid; the
// field helpers are text_fields.hpp's.
#include <Eigen/Core>

#include <fstream>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "tnr/cloud_files.hpp"
#include "tnr/text_fields.hpp"

namespace tnr::tools::cloud_text {

using Bytes = std::string;  // the whole file; std::string keeps it simple to slice as text too

inline bool read_all(const std::string& path, Bytes& out, std::string& error) {
  std::ifstream f(path, std::ios::binary);
  if (!f) {
    error = "cannot open " + path;
    return false;
  }
  std::ostringstream ss;
  ss << f.rdbuf();
  if (f.bad()) {
    error = "cannot read " + path;
    return false;
  }
  out = std::move(ss).str();
  return true;
}

using text::parse_double;
using text::parse_size;
using text::split_ws;
using text::trim;

// Adds one point, or counts it invalid (non-finite or exactly the drivers' "no return").
inline void add_point(CloudFile& c, double x, double y, double z) {
  const Eigen::Vector3f p(static_cast<float>(x), static_cast<float>(y), static_cast<float>(z));
  if (!p.allFinite() || (p.x() == 0.0f && p.y() == 0.0f && p.z() == 0.0f)) {
    ++c.dropped_invalid;
    return;
  }
  c.points.push_back(p);
}

// The pcap://FILE#N reader (cloud_pcap_scan.cpp).
CloudFile read_pcap_scan(const std::string& source, const std::string& lidar_config);

}  // namespace tnr::tools::cloud_text
