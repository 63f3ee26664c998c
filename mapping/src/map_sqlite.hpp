#pragma once
// What the map writer and reader share: the schema, RAII handles on SQLite, and the table
// checksums (the same function computes them on write and checks them on open).
#include <sqlite3.h>

#include <cstdint>
#include <string>

#include <Eigen/Geometry>

namespace tnr::mapping::detail {

// The schema, version 1 (docs/map_format.md). Blobs live in their own table so that reading
// the node index never touches a blob's pages.
inline constexpr const char* kSchemaSql =
    "CREATE TABLE meta(key TEXT PRIMARY KEY NOT NULL, value TEXT NOT NULL);"
    "CREATE TABLE nodes(id INTEGER PRIMARY KEY NOT NULL, time_s REAL NOT NULL, pose BLOB NOT NULL,"
    " points INTEGER NOT NULL, raw_points INTEGER NOT NULL, blob_bytes INTEGER NOT NULL);"
    "CREATE TABLE node_blobs(id INTEGER PRIMARY KEY NOT NULL, crc32 INTEGER NOT NULL, data BLOB NOT NULL);"
    "CREATE TABLE edges(seq INTEGER PRIMARY KEY NOT NULL, from_id INTEGER NOT NULL, to_id INTEGER NOT NULL,"
    " transform BLOB NOT NULL, covariance BLOB NOT NULL);"
    "CREATE TABLE checksums(name TEXT PRIMARY KEY NOT NULL, crc32 INTEGER NOT NULL);";

// Reserved `meta` keys the store itself writes (not part of MapMetadata).
inline constexpr const char* kKeyFormat = "format";
inline constexpr const char* kKeyFormatVersion = "format_version";
inline constexpr const char* kKeyNodeEncoding = "node_encoding";
inline constexpr const char* kFormatName = "tnrmap";

struct Db {
  sqlite3* handle = nullptr;
  Db() = default;
  Db(const Db&) = delete;
  Db& operator=(const Db&) = delete;
  ~Db() { close(); }
  void close() noexcept {
    if (handle) sqlite3_close_v2(handle);
    handle = nullptr;
  }
  std::string message() const { return handle ? sqlite3_errmsg(handle) : "no database"; }
  bool exec(const char* sql, std::string& error);
};

struct Stmt {
  sqlite3_stmt* handle = nullptr;
  Stmt() = default;
  Stmt(const Stmt&) = delete;
  Stmt& operator=(const Stmt&) = delete;
  ~Stmt() { finalize(); }
  void finalize() noexcept {
    if (handle) sqlite3_finalize(handle);
    handle = nullptr;
  }
  bool prepare(Db& db, const char* sql, std::string& error);
};

// Poses and transforms as 12 little-endian doubles: the rotation row-major, then the
// translation (bit-exact, unlike a quaternion round trip).
inline constexpr std::size_t kPoseBytes = 12 * sizeof(double);
inline constexpr std::size_t kCovarianceBytes = 36 * sizeof(double);
void pose_to_bytes(const Eigen::Isometry3d& T, std::uint8_t* out);
Eigen::Isometry3d pose_from_bytes(const std::uint8_t* in);

// CRC-32 over a canonical serialisation of each table, in key order ("meta", "nodes",
// "edges"). False with `error` when a query fails.
bool table_crc(Db& db, const std::string& table, std::uint32_t& crc, std::string& error);
inline constexpr const char* kChecksummedTables[] = {"meta", "nodes", "edges"};

}  // namespace tnr::mapping::detail
