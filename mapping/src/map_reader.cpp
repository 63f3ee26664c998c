// MapReader: open and verify a *.tnrmap (header, identity, version, table checksums), then
// hand out nodes one at a time, each blob verified against its CRC-32 as it is read.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>

#include "map_sqlite.hpp"
#include "node_codec.hpp"
#include "tnr/mapping/map_store.hpp"

namespace tnr::mapping {

using detail::Db;
using detail::Stmt;

struct MapReader::Impl {
  Db db;
  Stmt load_blob;
  MapMetadata metadata;
  std::vector<NodeInfo> nodes;
  std::vector<MapEdge> edges;
  int version = 0;
  std::uint64_t file_bytes = 0;
};

namespace {

std::uint32_t be32(const unsigned char* p) {
  return (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) | (std::uint32_t{p[2]} << 8) | p[3];
}

// The SQLite header says how big the file must be: check it first, so a truncated file is
// named as such rather than reported as some later query's "malformed" error.
MapStatus check_header(const std::filesystem::path& path, std::uint64_t& file_bytes) {
  std::error_code ec;
  file_bytes = std::filesystem::file_size(path, ec);
  if (ec) return MapStatus::failure("cannot read " + path.string() + ": " + ec.message());
  std::ifstream f(path, std::ios::binary);
  std::array<unsigned char, 100> h{};
  f.read(reinterpret_cast<char*>(h.data()), h.size());
  static constexpr char kMagic[] = "SQLite format 3";  // 16 bytes with its NUL
  if (f.gcount() < 16 || std::memcmp(h.data(), kMagic, 16) != 0)
    return MapStatus::failure("not a tnr map: not an SQLite file");
  if (f.gcount() < 100) return MapStatus::failure("truncated: " + std::to_string(file_bytes) + " bytes, not even an SQLite header");
  const std::uint32_t page = (h[16] << 8 | h[17]) == 1 ? 65536u : static_cast<std::uint32_t>(h[16] << 8 | h[17]);
  const std::uint32_t pages = be32(&h[28]);
  // The in-header page count is valid when the change counter matches "version-valid-for".
  if (be32(&h[24]) == be32(&h[92]) && pages != 0) {
    const std::uint64_t expected = std::uint64_t{page} * pages;
    if (file_bytes < expected)
      return MapStatus::failure("truncated: " + std::to_string(file_bytes) + " of " + std::to_string(expected) + " bytes");
  }
  if (be32(&h[68]) != kMapApplicationId) {
    char id[16];
    std::snprintf(id, sizeof id, "0x%08x", be32(&h[68]));
    return MapStatus::failure(std::string("not a tnr map: SQLite application_id ") + id + ", expected 0x544e524d ('TNRM')");
  }
  const auto version = static_cast<std::int32_t>(be32(&h[60]));
  if (version > kMapFormatVersion)
    return MapStatus::failure("map format version " + std::to_string(version) + " is newer than this tnr reads (" +
                              std::to_string(kMapFormatVersion) + ")");
  if (version < 1) return MapStatus::failure("map format version " + std::to_string(version) + " is not a valid version");
  return {};
}

// A rigid transform: finite, its rotation orthonormal and proper (to 1e-6: %.17g round trips
// and compounded edges stay far inside that).
bool rigid(const Eigen::Isometry3d& T) {
  if (!T.matrix().allFinite()) return false;
  const Eigen::Matrix3d R = T.linear();
  return (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() < 1e-6 && R.determinant() > 0;
}

// Contents whose checksums are right but which no writer of tnr makes: a map crafted, or
// written by a bug. Named by node or edge; empty when there is none.
std::string crafted_contents(const std::vector<NodeInfo>& nodes, const std::vector<MapEdge>& edges) {
  for (const NodeInfo& n : nodes) {
    if (!std::isfinite(n.time_s)) return "node " + std::to_string(n.id) + ": its time is not finite";
    if (!rigid(n.pose)) return "node " + std::to_string(n.id) + ": its pose is not a finite rigid transform";
  }
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> seen;
  for (const MapEdge& e : edges) {
    const std::string name = "edge " + std::to_string(e.from) + " -> " + std::to_string(e.to);
    if (e.from == e.to) return name + ": joins a node to itself";
    if (++seen[{e.from, e.to}] > 1) return name + ": written twice";
    if (!rigid(e.T_from_to)) return name + ": its transform is not a finite rigid transform";
    if (e.covariance.hasNaN()) return name + ": its covariance holds NaN";
  }
  return {};
}

MapStatus corrupt(const std::string& what, const std::string& detail) {
  return MapStatus::failure("corrupt map: " + what + (detail.empty() ? "" : ": " + detail));
}

}  // namespace

MapReader::MapReader() = default;
MapReader::~MapReader() = default;
void MapReader::close() noexcept { impl_.reset(); }

MapStatus MapReader::open(const std::filesystem::path& path) {
  close();
  auto r = std::make_unique<Impl>();
  if (auto s = check_header(path, r->file_bytes); !s) return s;
  if (sqlite3_open_v2(path.c_str(), &r->db.handle, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK)
    return MapStatus::failure("cannot open " + path.string() + ": " + r->db.message());
  std::string error;

  // Identity and version again through SQLite itself (the header check read the raw bytes).
  {
    Stmt s;
    if (!s.prepare(r->db, "PRAGMA user_version", error)) return corrupt("unreadable", error);
    if (sqlite3_step(s.handle) != SQLITE_ROW) return corrupt("unreadable", r->db.message());
    r->version = sqlite3_column_int(s.handle, 0);
  }

  // The checksums, written last by the writer: absent means the write never finished.
  std::map<std::string, std::uint32_t> sums;
  {
    Stmt s;
    if (!s.prepare(r->db, "SELECT name, crc32 FROM checksums", error))
      return corrupt("no checksums table (an unfinished write?)", error);
    int rc;
    while ((rc = sqlite3_step(s.handle)) == SQLITE_ROW)
      sums[reinterpret_cast<const char*>(sqlite3_column_text(s.handle, 0))] =
          static_cast<std::uint32_t>(sqlite3_column_int64(s.handle, 1));
    if (rc != SQLITE_DONE) return corrupt("checksums unreadable", r->db.message());
  }
  for (const char* table : detail::kChecksummedTables) {
    const auto it = sums.find(table);
    if (it == sums.end()) return corrupt(std::string("no checksum for the ") + table + " table (an unfinished write?)", "");
    std::uint32_t crc = 0;
    if (!detail::table_crc(r->db, table, crc, error)) return corrupt(std::string(table) + " table unreadable", error);
    if (crc != it->second) {
      char buf[96];
      std::snprintf(buf, sizeof buf, "stored 0x%08x, computed 0x%08x", it->second, crc);
      return corrupt(std::string(table) + " table checksum mismatch", buf);
    }
  }

  // Metadata, minus the store's own keys.
  {
    Stmt s;
    if (!s.prepare(r->db, "SELECT key, value FROM meta", error)) return corrupt("meta table unreadable", error);
    std::map<std::string, std::string> kv;
    while (sqlite3_step(s.handle) == SQLITE_ROW) {
      const auto* k = reinterpret_cast<const char*>(sqlite3_column_text(s.handle, 0));
      const auto* v = reinterpret_cast<const char*>(sqlite3_column_text(s.handle, 1));
      kv[k ? k : ""] = std::string(v ? v : "", static_cast<std::size_t>(sqlite3_column_bytes(s.handle, 1)));
    }
    if (kv[detail::kKeyFormat] != detail::kFormatName) return corrupt("meta says this is not a tnrmap", "");
    if (kv[detail::kKeyFormatVersion] != std::to_string(r->version))
      return corrupt("meta format_version '" + kv[detail::kKeyFormatVersion] + "' disagrees with the file's user_version " +
                         std::to_string(r->version), "");
    for (const char* k : {detail::kKeyFormat, detail::kKeyFormatVersion, detail::kKeyNodeEncoding}) kv.erase(k);
    if (!MapMetadata::from_key_values(kv, r->metadata, error)) return corrupt("metadata", error);
  }

  // The node index (no blobs).
  {
    Stmt s;
    if (!s.prepare(r->db, "SELECT id, time_s, pose, points, raw_points, blob_bytes FROM nodes ORDER BY id", error))
      return corrupt("nodes table unreadable", error);
    while (sqlite3_step(s.handle) == SQLITE_ROW) {
      if (sqlite3_column_bytes(s.handle, 2) != static_cast<int>(detail::kPoseBytes)) return corrupt("a node pose has the wrong size", "");
      NodeInfo n;
      n.id = static_cast<std::uint32_t>(sqlite3_column_int64(s.handle, 0));
      n.time_s = sqlite3_column_double(s.handle, 1);
      n.pose = detail::pose_from_bytes(static_cast<const std::uint8_t*>(sqlite3_column_blob(s.handle, 2)));
      n.points = static_cast<std::uint32_t>(sqlite3_column_int64(s.handle, 3));
      n.raw_points = static_cast<std::uint32_t>(sqlite3_column_int64(s.handle, 4));
      n.blob_bytes = static_cast<std::uint64_t>(sqlite3_column_int64(s.handle, 5));
      r->nodes.push_back(n);
    }
  }

  // The edges, each joining two indexed nodes.
  {
    Stmt s;
    if (!s.prepare(r->db, "SELECT seq, from_id, to_id, transform, covariance FROM edges ORDER BY seq", error))
      return corrupt("edges table unreadable", error);
    while (sqlite3_step(s.handle) == SQLITE_ROW) {
      if (sqlite3_column_bytes(s.handle, 3) != static_cast<int>(detail::kPoseBytes) ||
          sqlite3_column_bytes(s.handle, 4) != static_cast<int>(detail::kCovarianceBytes))
        return corrupt("an edge has the wrong size", "");
      MapEdge e;
      e.from = static_cast<std::uint32_t>(sqlite3_column_int64(s.handle, 1));
      e.to = static_cast<std::uint32_t>(sqlite3_column_int64(s.handle, 2));
      e.T_from_to = detail::pose_from_bytes(static_cast<const std::uint8_t*>(sqlite3_column_blob(s.handle, 3)));
      double cov[36];
      std::memcpy(cov, sqlite3_column_blob(s.handle, 4), sizeof cov);
      e.covariance = Eigen::Map<const Eigen::Matrix<double, 6, 6, Eigen::RowMajor>>(cov);
      r->edges.push_back(e);
    }
  }
  if (const std::string bad = crafted_contents(r->nodes, r->edges); !bad.empty()) return corrupt(bad, "");
  impl_ = std::move(r);
  for (const auto& e : impl_->edges)
    if (!find(e.from) || !find(e.to)) {
      close();
      return corrupt("an edge (" + std::to_string(e.from) + " -> " + std::to_string(e.to) + ") names a node not in the map", "");
    }
  if (!impl_->load_blob.prepare(impl_->db, "SELECT crc32, data FROM node_blobs WHERE id = ?", error)) {
    close();
    return corrupt("node_blobs table unreadable", error);
  }
  return {};
}

const MapMetadata& MapReader::metadata() const noexcept {
  static const MapMetadata none;
  return impl_ ? impl_->metadata : none;
}
const std::vector<NodeInfo>& MapReader::nodes() const noexcept {
  static const std::vector<NodeInfo> none;
  return impl_ ? impl_->nodes : none;
}
const std::vector<MapEdge>& MapReader::edges() const noexcept {
  static const std::vector<MapEdge> none;
  return impl_ ? impl_->edges : none;
}
int MapReader::format_version() const noexcept { return impl_ ? impl_->version : 0; }
std::uint64_t MapReader::file_bytes() const noexcept { return impl_ ? impl_->file_bytes : 0; }

const NodeInfo* MapReader::find(std::uint32_t id) const noexcept {
  if (!impl_) return nullptr;
  const auto& v = impl_->nodes;
  const auto it = std::lower_bound(v.begin(), v.end(), id, [](const NodeInfo& n, std::uint32_t k) { return n.id < k; });
  return it != v.end() && it->id == id ? &*it : nullptr;
}

MapStatus MapReader::load_node(std::uint32_t id, MapNode& node) {
  if (!impl_) return MapStatus::failure("map is not open");
  const NodeInfo* info = find(id);
  const std::string name = "node " + std::to_string(id);
  if (!info) return MapStatus::failure(name + " is not in the map");
  sqlite3_stmt* s = impl_->load_blob.handle;
  sqlite3_reset(s);
  sqlite3_bind_int64(s, 1, id);
  const int rc = sqlite3_step(s);
  if (rc != SQLITE_ROW) {
    const std::string why = rc == SQLITE_DONE ? "its blob is missing" : impl_->db.message();
    sqlite3_reset(s);
    return corrupt(name, why);
  }
  const auto stored = static_cast<std::uint32_t>(sqlite3_column_int64(s, 0));
  const auto* data = static_cast<const std::uint8_t*>(sqlite3_column_blob(s, 1));
  const std::span<const std::uint8_t> blob(data, static_cast<std::size_t>(sqlite3_column_bytes(s, 1)));
  MapStatus result;
  std::string error;
  if (blob.size() != info->blob_bytes) {
    result = corrupt(name, "blob is " + std::to_string(blob.size()) + " bytes, the index says " + std::to_string(info->blob_bytes));
  } else if (const std::uint32_t crc = detail::crc32_of(blob); crc != stored) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "blob checksum mismatch (stored 0x%08x, computed 0x%08x)", stored, crc);
    result = corrupt(name, buf);
  } else if (!detail::decode_node_blob(blob, node, error)) {
    result = corrupt(name, error);
  } else if (node.local_map.size() != info->points || node.raw_points.size() != info->raw_points) {
    result = corrupt(name, "point counts disagree with the index");
  }
  sqlite3_reset(s);  // releases the blob's pages before the next load
  if (!result) return result;
  node.id = info->id;
  node.time_s = info->time_s;
  node.pose = info->pose;
  return result;
}

MapStatus verify_nodes(MapReader& reader) {
  MapNode scratch;
  for (const NodeInfo& info : reader.nodes())
    if (MapStatus s = reader.load_node(info.id, scratch); !s) return s;
  return {};
}

MapStatus read_map(const std::filesystem::path& path, TopometricMap& map) {
  MapReader r;
  if (auto s = r.open(path); !s) return s;
  TopometricMap m;
  m.metadata = r.metadata();
  m.edges = r.edges();
  m.nodes.resize(r.nodes().size());
  for (std::size_t i = 0; i < m.nodes.size(); ++i)
    if (auto s = r.load_node(r.nodes()[i].id, m.nodes[i]); !s) return s;
  map = std::move(m);
  return {};
}

bool chain_edges(const MapReader& reader, std::vector<const MapEdge*>& chain, std::string& error) {
  std::map<std::pair<std::uint32_t, std::uint32_t>, const MapEdge*> by_ends;
  for (const MapEdge& e : reader.edges()) by_ends.emplace(std::pair{e.from, e.to}, &e);
  const auto& nodes = reader.nodes();
  chain.clear();
  for (std::size_t i = 0; i + 1 < nodes.size(); ++i) {
    const auto it = by_ends.find({nodes[i].id, nodes[i + 1].id});
    if (it == by_ends.end())
      return error = "not a chain: no edge from node " + std::to_string(nodes[i].id) + " to node " +
                     std::to_string(nodes[i + 1].id), false;
    chain.push_back(it->second);
  }
  return true;
}

std::vector<Eigen::Vector2d> taught_route(const MapReader& reader) {
  if (!reader.metadata().taught_path.empty()) return reader.metadata().taught_path;
  std::vector<Eigen::Vector2d> xy;
  xy.reserve(reader.nodes().size());
  for (const NodeInfo& n : reader.nodes()) xy.push_back(n.pose.translation().head<2>());
  return xy;
}

}  // namespace tnr::mapping
