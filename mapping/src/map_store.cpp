// MapWriter: a new *.tnrmap written whole under a temporary name, then renamed over the old
// one. SQLite's own journal is switched off for the temporary: nobody else can see it and the
// rename is what makes the write atomic, so journalling it would only double the I/O.
#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <set>

#include "map_sqlite.hpp"
#include "node_codec.hpp"
#include "tnr/mapping/map_store.hpp"

namespace tnr::mapping {

using detail::Db;
using detail::Stmt;

struct MapWriter::Impl {
  std::filesystem::path target, temporary;
  int lock_fd = -1;  // the temporary, flock()ed while this writer lives: its mark of being in use
  Db db;
  Stmt insert_node, insert_blob, insert_edge;
  std::set<std::uint32_t> ids;
  std::int64_t next_edge = 0;
  std::vector<std::uint8_t> blob;  // reused between nodes
  std::string failed;              // a write failed: commit() refuses

  MapStatus fail(std::string why) {
    if (failed.empty()) failed = why;
    return MapStatus::failure(std::move(why));
  }
};

namespace {

std::string errno_text(const std::string& what, const std::filesystem::path& p) {
  return what + " " + p.string() + ": " + std::strerror(errno);
}

bool fsync_path(const std::filesystem::path& p, bool directory, std::string& error) {
  const int fd = ::open(p.c_str(), (directory ? O_RDONLY | O_DIRECTORY : O_RDWR) | O_CLOEXEC);
  if (fd < 0) return error = errno_text("cannot open", p), false;
  const bool ok = ::fsync(fd) == 0;
  if (!ok) error = errno_text("cannot fsync", p);
  ::close(fd);
  return ok;
}

// ".NAME.tmp-": the prefix of every temporary open() makes for NAME (mkstemp adds 6 characters).
std::string temporary_prefix(const std::filesystem::path& target) {
  std::string name = ".";  // appended, not "." + name: GCC 12 warns falsely (-Wrestrict) on that
  name += target.filename().string();
  name += ".tmp-";
  return name;
}

// Removes the temporaries of earlier writers of `target` that were killed (their lock died with
// them); a temporary whose writer still runs holds its lock and is left alone.
void remove_stale_temporaries(const std::filesystem::path& folder, const std::filesystem::path& target) {
  const std::string prefix = temporary_prefix(target);
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(folder, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.size() != prefix.size() + 6 || name.compare(0, prefix.size(), prefix) != 0) continue;
    const int fd = ::open(entry.path().c_str(), O_RDONLY | O_CLOEXEC | O_NOFOLLOW);
    if (fd < 0) continue;
    if (::flock(fd, LOCK_EX | LOCK_NB) == 0) ::unlink(entry.path().c_str());
    ::close(fd);
  }
}

}  // namespace

MapWriter::MapWriter() = default;
MapWriter::~MapWriter() { abort(); }

bool MapWriter::is_open() const noexcept { return impl_ != nullptr; }

const std::filesystem::path& MapWriter::temporary_path() const noexcept {
  static const std::filesystem::path none;
  return impl_ ? impl_->temporary : none;
}

MapStatus MapWriter::open(const std::filesystem::path& path, const MapMetadata& metadata) {
  abort();
  auto impl = std::make_unique<Impl>();
  impl->target = path;
  // A dot-name and a suffix that is not .tnrmap: a left-over temporary is never taken for a map.
  const std::filesystem::path folder = path.has_parent_path() ? path.parent_path() : std::filesystem::path(".");
  std::string pattern = (folder / (temporary_prefix(path) + "XXXXXX")).string();
  const int fd = ::mkostemp(pattern.data(), O_CLOEXEC);
  if (fd < 0) return MapStatus::failure(errno_text("cannot create a temporary beside", path));
  ::flock(fd, LOCK_EX);  // never blocks: the file is new
  impl->lock_fd = fd;
  impl->temporary = pattern;
  impl_ = std::move(impl);  // from here on abort() removes the temporary
  Impl& w = *impl_;

  std::string error;
  if (sqlite3_open_v2(w.temporary.c_str(), &w.db.handle, SQLITE_OPEN_READWRITE, nullptr) != SQLITE_OK) {
    const std::string why = "cannot open " + w.temporary.string() + ": " + w.db.message();
    abort();
    return MapStatus::failure(why);
  }
  const std::string pragmas = "PRAGMA journal_mode=OFF; PRAGMA synchronous=OFF; PRAGMA application_id=" +
                              std::to_string(static_cast<std::int32_t>(kMapApplicationId)) +
                              "; PRAGMA user_version=" + std::to_string(kMapFormatVersion) + ";";
  if (!w.db.exec(pragmas.c_str(), error) || !w.db.exec("BEGIN", error) || !w.db.exec(detail::kSchemaSql, error)) {
    abort();
    return MapStatus::failure("cannot initialise the map: " + error);
  }
  Stmt meta;
  if (!meta.prepare(w.db, "INSERT INTO meta(key, value) VALUES(?, ?)", error) ||
      !w.insert_node.prepare(w.db, "INSERT INTO nodes VALUES(?, ?, ?, ?, ?, ?)", error) ||
      !w.insert_blob.prepare(w.db, "INSERT INTO node_blobs VALUES(?, ?, ?)", error) ||
      !w.insert_edge.prepare(w.db, "INSERT INTO edges VALUES(?, ?, ?, ?, ?)", error)) {
    abort();
    return MapStatus::failure("cannot prepare the map: " + error);
  }
  auto kv = metadata.to_key_values();
  kv[detail::kKeyFormat] = detail::kFormatName;
  kv[detail::kKeyFormatVersion] = std::to_string(kMapFormatVersion);
  kv[detail::kKeyNodeEncoding] =
      "tnrn-1: 24-byte header, then (zlib-deflated when flag 1) byte-shuffled float32 x[n] y[n] z[n] "
      "variance[n] raw_x[m] raw_y[m] raw_z[m], then uint8 class[n]; docs/map_format.md";
  for (const auto& [k, v] : kv) {
    sqlite3_bind_text(meta.handle, 1, k.data(), static_cast<int>(k.size()), SQLITE_TRANSIENT);
    sqlite3_bind_text(meta.handle, 2, v.data(), static_cast<int>(v.size()), SQLITE_TRANSIENT);
    if (sqlite3_step(meta.handle) != SQLITE_DONE) {
      const std::string why = "cannot write metadata: " + w.db.message();
      abort();
      return MapStatus::failure(why);
    }
    sqlite3_reset(meta.handle);
  }
  return {};
}

MapStatus MapWriter::add_node(const MapNode& node) {
  if (!impl_) return MapStatus::failure("map writer is not open");
  Impl& w = *impl_;
  if (!w.failed.empty()) return MapStatus::failure(w.failed);
  if (!w.ids.insert(node.id).second) return w.fail("node " + std::to_string(node.id) + " written twice");
  detail::encode_node_blob(node, w.blob);
  const std::uint32_t crc = detail::crc32_of(w.blob);
  std::uint8_t pose[detail::kPoseBytes];
  detail::pose_to_bytes(node.pose, pose);

  sqlite3_stmt* s = w.insert_node.handle;
  sqlite3_bind_int64(s, 1, node.id);
  sqlite3_bind_double(s, 2, node.time_s);
  sqlite3_bind_blob(s, 3, pose, sizeof pose, SQLITE_TRANSIENT);
  sqlite3_bind_int64(s, 4, static_cast<sqlite3_int64>(node.local_map.size()));
  sqlite3_bind_int64(s, 5, static_cast<sqlite3_int64>(node.raw_points.size()));
  sqlite3_bind_int64(s, 6, static_cast<sqlite3_int64>(w.blob.size()));
  const bool node_ok = sqlite3_step(s) == SQLITE_DONE;
  sqlite3_reset(s);
  s = w.insert_blob.handle;
  sqlite3_bind_int64(s, 1, node.id);
  sqlite3_bind_int64(s, 2, crc);
  sqlite3_bind_blob(s, 3, w.blob.data(), static_cast<int>(w.blob.size()), SQLITE_STATIC);
  const bool blob_ok = node_ok && sqlite3_step(s) == SQLITE_DONE;
  sqlite3_reset(s);
  if (!blob_ok) return w.fail("cannot write node " + std::to_string(node.id) + ": " + w.db.message());
  return {};
}

MapStatus MapWriter::add_edge(const MapEdge& edge) {
  if (!impl_) return MapStatus::failure("map writer is not open");
  Impl& w = *impl_;
  if (!w.failed.empty()) return MapStatus::failure(w.failed);
  std::uint8_t T[detail::kPoseBytes];
  detail::pose_to_bytes(edge.T_from_to, T);
  double cov[36];
  Eigen::Map<Eigen::Matrix<double, 6, 6, Eigen::RowMajor>> cov_rows(cov);
  cov_rows = edge.covariance;  // row-major on disk, whatever Eigen uses in memory
  sqlite3_stmt* s = w.insert_edge.handle;
  sqlite3_bind_int64(s, 1, w.next_edge++);
  sqlite3_bind_int64(s, 2, edge.from);
  sqlite3_bind_int64(s, 3, edge.to);
  sqlite3_bind_blob(s, 4, T, sizeof T, SQLITE_TRANSIENT);
  sqlite3_bind_blob(s, 5, cov, sizeof cov, SQLITE_TRANSIENT);
  const bool ok = sqlite3_step(s) == SQLITE_DONE;
  sqlite3_reset(s);
  if (!ok) return w.fail("cannot write an edge: " + w.db.message());
  return {};
}

MapStatus MapWriter::commit() {
  if (!impl_) return MapStatus::failure("map writer is not open");
  Impl& w = *impl_;
  auto refuse = [this](std::string why) {
    abort();
    return MapStatus::failure(std::move(why));
  };
  if (!w.failed.empty()) return refuse(w.failed);
  std::string error;
  {
    // Every edge must join two nodes of this map.
    Stmt s;
    if (!s.prepare(w.db, "SELECT seq, from_id, to_id FROM edges", error)) return refuse(error);
    while (sqlite3_step(s.handle) == SQLITE_ROW) {
      const auto from = static_cast<std::uint32_t>(sqlite3_column_int64(s.handle, 1));
      const auto to = static_cast<std::uint32_t>(sqlite3_column_int64(s.handle, 2));
      if (!w.ids.count(from) || !w.ids.count(to))
        return refuse("edge " + std::to_string(sqlite3_column_int64(s.handle, 0)) + " (" + std::to_string(from) + " -> " +
                      std::to_string(to) + ") names a node not in the map");
    }
  }
  // The checksums go in last: a temporary killed before this point has none and never opens.
  Stmt put;
  if (!put.prepare(w.db, "INSERT INTO checksums VALUES(?, ?)", error)) return refuse(error);
  for (const char* table : detail::kChecksummedTables) {
    std::uint32_t crc = 0;
    if (!detail::table_crc(w.db, table, crc, error)) return refuse("cannot checksum " + std::string(table) + ": " + error);
    sqlite3_bind_text(put.handle, 1, table, -1, SQLITE_STATIC);
    sqlite3_bind_int64(put.handle, 2, crc);
    if (sqlite3_step(put.handle) != SQLITE_DONE) return refuse("cannot write checksums: " + w.db.message());
    sqlite3_reset(put.handle);
  }
  put.finalize();
  w.insert_node.finalize();
  w.insert_blob.finalize();
  w.insert_edge.finalize();
  if (!w.db.exec("COMMIT", error)) return refuse("cannot commit the map: " + error);
  if (sqlite3_close(w.db.handle) != SQLITE_OK) return refuse("cannot close the map: " + w.db.message());
  w.db.handle = nullptr;
  if (!fsync_path(w.temporary, false, error)) return refuse(error);
  if (::rename(w.temporary.c_str(), w.target.c_str()) != 0)
    return refuse(errno_text("cannot rename the new map over", w.target));
  w.temporary.clear();  // renamed: nothing for abort() to remove
  const std::filesystem::path folder = w.target.has_parent_path() ? w.target.parent_path() : ".";
  const bool synced = fsync_path(folder, true, error);  // makes the rename itself durable
  ::close(w.lock_fd);
  const std::filesystem::path target = w.target;
  impl_.reset();
  if (synced) remove_stale_temporaries(folder, target);
  if (!synced) return MapStatus::failure(error);
  return {};
}

void MapWriter::abort() noexcept {
  if (!impl_) return;
  impl_->insert_node.finalize();
  impl_->insert_blob.finalize();
  impl_->insert_edge.finalize();
  impl_->db.close();
  if (!impl_->temporary.empty()) ::unlink(impl_->temporary.c_str());
  if (impl_->lock_fd >= 0) ::close(impl_->lock_fd);
  impl_.reset();
}

MapStatus write_map(const std::filesystem::path& path, const TopometricMap& map) {
  MapWriter w;
  if (auto s = w.open(path, map.metadata); !s) return s;
  for (const auto& n : map.nodes)
    if (auto s = w.add_node(n); !s) return s;
  for (const auto& e : map.edges)
    if (auto s = w.add_edge(e); !s) return s;
  return w.commit();
}

}  // namespace tnr::mapping
