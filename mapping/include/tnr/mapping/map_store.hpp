#pragma once
// The *.tnrmap store: one SQLite file per topometric map (format: docs/map_format.md).
//
//  - Versioned: PRAGMA application_id 'TNRM' and user_version = format version; a file without
//    them (another SQLite database) or from a newer format is refused.
//  - Self-describing: the schema lives in the file; the `meta` table says what it holds and
//    how a node blob is encoded.
//  - Checksummed: each node blob has its CRC-32 beside it, verified when the node is loaded;
//    the metadata, the node index and the edges each have a table CRC-32, verified on open.
//  - Atomic: MapWriter writes a complete new file under a temporary name in the same folder,
//    fsyncs it and renames it over the old map only in commit(). A crash or kill at any point
//    leaves the previous map intact; a left-over temporary never carries the map's name and
//    does not open (it has no checksums until the very end).
//  - Node by node: MapReader::open reads the metadata, the node index and the edges (small);
//    load_node reads one node's blob.
//
// Errors are MapStatus values with a one-line reason; nothing here throws. Offline and
// background use: these allocate. One MapReader / MapWriter per thread.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "tnr/mapping/topometric_map.hpp"

namespace tnr::mapping {

inline constexpr std::uint32_t kMapApplicationId = 0x544E524D;  // "TNRM"
inline constexpr int kMapFormatVersion = 1;

struct MapStatus {
  std::string error;  // empty: success; else why, on one line
  bool ok() const noexcept { return error.empty(); }
  explicit operator bool() const noexcept { return ok(); }
  static MapStatus failure(std::string why) { return MapStatus{std::move(why)}; }
};

// A node as the index lists it, without its point blob.
struct NodeInfo {
  std::uint32_t id = 0;
  double time_s = 0;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  std::uint32_t points = 0;      // local-map points
  std::uint32_t raw_points = 0;  // raw scan points stored (0: none)
  std::uint64_t blob_bytes = 0;  // the encoded blob's size in the file
};

class MapWriter {
 public:
  MapWriter();
  ~MapWriter();  // without commit(): the temporary is removed, the old map untouched
  MapWriter(const MapWriter&) = delete;
  MapWriter& operator=(const MapWriter&) = delete;

  // Starts a new map that will replace `path` on commit(). Creates the temporary
  // `<folder>/.<name>.tmp-XXXXXX` beside it.
  MapStatus open(const std::filesystem::path& path, const MapMetadata& metadata);
  // Node ids must be unique; edges must name nodes written (checked at commit()).
  MapStatus add_node(const MapNode& node);
  MapStatus add_edge(const MapEdge& edge);
  // Writes the checksums, closes, fsyncs, renames over `path`, fsyncs the folder.
  MapStatus commit();
  // Drops everything written since open(); the old map stays as it was.
  void abort() noexcept;

  bool is_open() const noexcept;
  const std::filesystem::path& temporary_path() const noexcept;  // while open (tests, messages)

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

class MapReader {
 public:
  MapReader();
  ~MapReader();
  MapReader(const MapReader&) = delete;
  MapReader& operator=(const MapReader&) = delete;

  // Opens and verifies the file: application id, format version, schema, the table checksums
  // of metadata / node index / edges, edges naming known nodes. Node blobs are not read.
  MapStatus open(const std::filesystem::path& path);
  void close() noexcept;

  const MapMetadata& metadata() const noexcept;
  const std::vector<NodeInfo>& nodes() const noexcept;  // by increasing id
  const std::vector<MapEdge>& edges() const noexcept;   // in the order written
  const NodeInfo* find(std::uint32_t id) const noexcept;  // null when absent
  int format_version() const noexcept;
  std::uint64_t file_bytes() const noexcept;

  // Reads and verifies one node's blob (CRC-32), decodes it into `node` (id, time and pose
  // from the index). Reuses `node.local_map` when its capacity suffices.
  MapStatus load_node(std::uint32_t id, MapNode& node);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The route as taught, in the map frame: a pruned map's `metadata().taught_path`, or, for a
// dense map (none stored), its nodes' positions, which are the route there.
std::vector<Eigen::Vector2d> taught_route(const MapReader& reader);

// The chain: the edge from each node to the next, in node order (teach writes one per
// consecutive pair; prune writes one per pair of kept nodes). False, with `error` naming the
// first pair without one, when the map is not a chain.
bool chain_edges(const MapReader& reader, std::vector<const MapEdge*>& chain, std::string& error);

// Reads and verifies every node's blob (load_node: its checksum, its decoding), so that a map
// which cannot be used whole is refused before a mission, not found damaged half-way down the
// route. The first failure names the node.
MapStatus verify_nodes(MapReader& reader);

// Whole-map conveniences built on the two classes above.
MapStatus write_map(const std::filesystem::path& path, const TopometricMap& map);
MapStatus read_map(const std::filesystem::path& path, TopometricMap& map);

}  // namespace tnr::mapping
