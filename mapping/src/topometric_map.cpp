// MapMetadata <-> the store's key/value text, and route figures from the edges.
#include "tnr/mapping/topometric_map.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>

namespace tnr::mapping {
namespace {

constexpr std::string_view kExtraPrefix = "extra.";

// The named fields' keys; anything else read back goes to `extra`.
constexpr std::string_view kNamed[] = {"sensor",     "extrinsic",   "config.icp",     "config.elevation",
                                       "teach_date", "tnr_version", "source_captures", "taught_path",
                                       "taught_path_spans", "corridors", "corridor.level", "corridor.model"};

std::string format_matrix(const Eigen::Matrix4d& T) {
  // %.17g: every double reads back to the same bits.
  std::string s;
  char buf[32];
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) {
      std::snprintf(buf, sizeof buf, "%.17g", T(r, c));
      s += buf;
      s += c == 3 ? '\n' : ' ';
    }
  return s;
}

// Whitespace-separated finite numbers; false on anything else (a field must not be half read).
bool parse_numbers(std::string_view text, std::vector<double>& out) {
  out.clear();
  std::size_t i = 0;
  while (i < text.size()) {
    while (i < text.size() && (text[i] == ' ' || text[i] == '\n' || text[i] == '\t')) ++i;
    if (i == text.size()) break;
    double v = 0;
    const auto [p, ec] = std::from_chars(text.data() + i, text.data() + text.size(), v);
    if (ec != std::errc() || !std::isfinite(v)) return false;
    out.push_back(v);
    i = static_cast<std::size_t>(p - text.data());
  }
  return true;
}

bool parse_matrix(std::string_view text, Eigen::Matrix4d& T) {
  std::vector<double> v;
  if (!parse_numbers(text, v) || v.size() != 16) return false;
  for (int k = 0; k < 16; ++k) T(k / 4, k % 4) = v[static_cast<std::size_t>(k)];
  return true;
}

// "x y" per line.
bool parse_path(std::string_view text, std::vector<Eigen::Vector2d>& path) {
  std::vector<double> v;
  if (!parse_numbers(text, v) || v.size() % 2 != 0) return false;
  path.clear();
  for (std::size_t k = 0; k < v.size(); k += 2) path.emplace_back(v[k], v[k + 1]);
  return true;
}

// One index per line: ascending, the first 0, each inside a path of `points`.
bool parse_spans(std::string_view text, std::size_t points, std::vector<std::size_t>& spans) {
  std::vector<double> v;
  if (!parse_numbers(text, v) || v.empty() || v.front() != 0.0) return false;
  spans.clear();
  for (const double x : v) {
    if (x < 0 || x != std::floor(x) || x >= static_cast<double>(points)) return false;
    const auto i = static_cast<std::size_t>(x);
    if (!spans.empty() && i <= spans.back()) return false;
    spans.push_back(i);
  }
  return true;
}

// "node left right" per line: node ids whole and ascending, both offsets >= 0.
bool parse_corridors(std::string_view text, std::vector<NodeCorridor>& out) {
  std::vector<double> v;
  if (!parse_numbers(text, v) || v.empty() || v.size() % 3 != 0) return false;
  out.clear();
  for (std::size_t k = 0; k < v.size(); k += 3) {
    if (v[k] < 0 || v[k] != std::floor(v[k]) || v[k] > 4294967295.0 || v[k + 1] < 0 || v[k + 2] < 0) return false;
    const auto id = static_cast<std::uint32_t>(v[k]);
    if (!out.empty() && id <= out.back().node) return false;
    out.push_back({id, v[k + 1], v[k + 2]});
  }
  return true;
}

}  // namespace

std::map<std::string, std::string> MapMetadata::to_key_values() const {
  std::map<std::string, std::string> kv;
  kv["sensor"] = sensor;
  kv["extrinsic"] = format_matrix(extrinsic);
  kv["config.icp"] = icp_config;
  kv["config.elevation"] = elevation_config;
  kv["teach_date"] = teach_date;
  kv["tnr_version"] = tnr_version;
  std::string captures;
  for (const auto& c : source_captures) captures += c + '\n';
  kv["source_captures"] = captures;
  if (!taught_path.empty()) {
    std::string path;
    char buf[64];
    for (const auto& p : taught_path) {
      std::snprintf(buf, sizeof buf, "%.17g %.17g\n", p.x(), p.y());
      path += buf;
    }
    kv["taught_path"] = path;
  }
  if (!taught_path_spans.empty()) {
    std::string spans;
    for (const std::size_t i : taught_path_spans) spans += std::to_string(i) + '\n';
    kv["taught_path_spans"] = spans;
  }
  if (!corridors.empty()) {
    std::string text;
    char buf[96];
    for (const NodeCorridor& c : corridors) {
      std::snprintf(buf, sizeof buf, "%u %.17g %.17g\n", c.node, c.left_m, c.right_m);
      text += buf;
    }
    kv["corridors"] = text;
    char level[32];
    std::snprintf(level, sizeof level, "%.17g", corridor_level);
    kv["corridor.level"] = level;
    kv["corridor.model"] = corridor_model;
  }
  for (const auto& [k, v] : extra) kv[std::string(kExtraPrefix) + k] = v;
  return kv;
}

bool MapMetadata::from_key_values(const std::map<std::string, std::string>& kv, MapMetadata& out, std::string& error) {
  MapMetadata m;
  auto get = [&](std::string_view key, std::string& field) {
    if (const auto it = kv.find(std::string(key)); it != kv.end()) field = it->second;
  };
  get("sensor", m.sensor);
  get("config.icp", m.icp_config);
  get("config.elevation", m.elevation_config);
  get("teach_date", m.teach_date);
  get("tnr_version", m.tnr_version);
  if (const auto it = kv.find("extrinsic"); it != kv.end() && !parse_matrix(it->second, m.extrinsic))
    return error = "metadata 'extrinsic' is not 16 numbers", false;
  if (const auto it = kv.find("source_captures"); it != kv.end()) {
    std::size_t b = 0;
    const std::string& s = it->second;
    while (b < s.size()) {
      std::size_t e = s.find('\n', b);
      if (e == std::string::npos) e = s.size();
      m.source_captures.push_back(s.substr(b, e - b));
      b = e + 1;
    }
  }
  if (const auto it = kv.find("taught_path"); it != kv.end() && !parse_path(it->second, m.taught_path))
    return error = "metadata 'taught_path' is not pairs of finite numbers", false;
  if (const auto it = kv.find("taught_path_spans");
      it != kv.end() && !parse_spans(it->second, m.taught_path.size(), m.taught_path_spans))
    return error = "metadata 'taught_path_spans' is not ascending indices into 'taught_path' from 0", false;
  if (const auto it = kv.find("corridors"); it != kv.end()) {
    if (!parse_corridors(it->second, m.corridors))
      return error = "metadata 'corridors' is not 'node left right' lines (ascending node ids, offsets >= 0)", false;
    std::vector<double> level;
    const auto lv = kv.find("corridor.level");
    if (lv == kv.end() || !parse_numbers(lv->second, level) || level.size() != 1 || !(level[0] > 0 && level[0] < 1))
      return error = "metadata 'corridor.level' is not one probability in (0, 1)", false;
    m.corridor_level = level[0];
    get("corridor.model", m.corridor_model);
  }
  for (const auto& [k, v] : kv) {
    if (std::find(std::begin(kNamed), std::end(kNamed), k) != std::end(kNamed)) continue;
    m.extra[k.starts_with(kExtraPrefix) ? k.substr(kExtraPrefix.size()) : k] = v;
  }
  out = std::move(m);
  return true;
}

RouteStats route_stats(const std::vector<MapEdge>& edges) {
  RouteStats s;
  s.edges = edges.size();
  if (edges.empty()) return s;
  s.spacing_min_m = std::numeric_limits<double>::infinity();
  for (const auto& e : edges) {
    const double d = e.T_from_to.translation().norm();
    s.length_m += d;
    s.spacing_min_m = std::min(s.spacing_min_m, d);
    s.spacing_max_m = std::max(s.spacing_max_m, d);
  }
  s.spacing_mean_m = s.length_m / static_cast<double>(edges.size());
  return s;
}

}  // namespace tnr::mapping
