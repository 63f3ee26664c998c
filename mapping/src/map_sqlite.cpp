#include "map_sqlite.hpp"

#include <cstring>
#include <span>

#include "node_codec.hpp"

namespace tnr::mapping::detail {

bool Db::exec(const char* sql, std::string& error) {
  char* msg = nullptr;
  if (sqlite3_exec(handle, sql, nullptr, nullptr, &msg) == SQLITE_OK) return true;
  error = msg ? msg : message();
  sqlite3_free(msg);
  return false;
}

bool Stmt::prepare(Db& db, const char* sql, std::string& error) {
  finalize();
  if (sqlite3_prepare_v2(db.handle, sql, -1, &handle, nullptr) == SQLITE_OK) return true;
  error = db.message();
  return false;
}

void pose_to_bytes(const Eigen::Isometry3d& T, std::uint8_t* out) {
  double v[12];
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) v[r * 3 + c] = T.linear()(r, c);
  for (int r = 0; r < 3; ++r) v[9 + r] = T.translation()(r);
  std::memcpy(out, v, sizeof v);
}

Eigen::Isometry3d pose_from_bytes(const std::uint8_t* in) {
  double v[12];
  std::memcpy(v, in, sizeof v);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) T.linear()(r, c) = v[r * 3 + c];
  for (int r = 0; r < 3; ++r) T.translation()(r) = v[9 + r];
  return T;
}

namespace {

// Each column in turn: integers as 8 little-endian bytes, reals by their bits, text and blobs
// as their 8-byte length then their bytes (so no two different rows serialise alike).
std::uint32_t crc_column(sqlite3_stmt* s, int col, std::uint32_t crc) {
  auto add = [&](const void* p, std::size_t n) {
    return crc32_of(std::span<const std::uint8_t>(static_cast<const std::uint8_t*>(p), n), crc);
  };
  const int type = sqlite3_column_type(s, col);
  const std::uint8_t tag = static_cast<std::uint8_t>(type);
  crc = add(&tag, 1);
  switch (type) {
    case SQLITE_INTEGER: {
      const sqlite3_int64 v = sqlite3_column_int64(s, col);
      return add(&v, 8);
    }
    case SQLITE_FLOAT: {
      const double v = sqlite3_column_double(s, col);
      return add(&v, 8);
    }
    case SQLITE_TEXT:
    case SQLITE_BLOB: {
      const void* p = type == SQLITE_TEXT ? static_cast<const void*>(sqlite3_column_text(s, col)) : sqlite3_column_blob(s, col);
      const std::uint64_t n = static_cast<std::uint64_t>(sqlite3_column_bytes(s, col));
      crc = add(&n, 8);
      return n ? add(p, n) : crc;
    }
    default:
      return crc;
  }
}

}  // namespace

bool table_crc(Db& db, const std::string& table, std::uint32_t& crc, std::string& error) {
  const char* sql = nullptr;
  if (table == "meta") sql = "SELECT key, value FROM meta ORDER BY key";
  else if (table == "nodes") sql = "SELECT id, time_s, pose, points, raw_points, blob_bytes FROM nodes ORDER BY id";
  else if (table == "edges") sql = "SELECT seq, from_id, to_id, transform, covariance FROM edges ORDER BY seq";
  else return error = "no checksum rule for table " + table, false;
  Stmt s;
  if (!s.prepare(db, sql, error)) return false;
  crc = 0;
  int rc;
  while ((rc = sqlite3_step(s.handle)) == SQLITE_ROW)
    for (int c = 0; c < sqlite3_column_count(s.handle); ++c) crc = crc_column(s.handle, c, crc);
  if (rc != SQLITE_DONE) return error = db.message(), false;
  return true;
}

}  // namespace tnr::mapping::detail
