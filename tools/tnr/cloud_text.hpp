#pragma once
// The text and file helpers the cloud readers share (cloud_files.cpp, cloud_pcap_scan.cpp,
// transform_file.cpp): the whole file read at once, blank-split words, strict numbers.
#include <Eigen/Core>

#include <cctype>
#include <charconv>
#include <cstdint>
#include <fstream>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "tnr/cloud_files.hpp"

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

inline std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t' || s.front() == '\r')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

inline std::vector<std::string_view> split_ws(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && std::isspace(static_cast<unsigned char>(line[i]))) ++i;
    const std::size_t b = i;
    while (i < line.size() && !std::isspace(static_cast<unsigned char>(line[i]))) ++i;
    if (i > b) out.push_back(line.substr(b, i - b));
  }
  return out;
}

// A number in text: from_chars takes neither a leading '+' nor blanks, which files do have.
inline bool parse_double(std::string_view s, double& v) {
  s = trim(s);
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  if (s.empty()) return false;
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  return ec == std::errc() && p == s.data() + s.size();
}

inline bool parse_size(std::string_view s, std::uint64_t& v) {
  s = trim(s);
  if (s.empty()) return false;
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  return ec == std::errc() && p == s.data() + s.size();
}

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
