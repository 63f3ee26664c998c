// The *.tnrmap store: bit-exact round trips, nodes loaded one by one, every kind of corruption
// refused with its reason, and atomic replacement proven by SIGKILLing a writer mid-write.
#include <gtest/gtest.h>

#include <limits>
#include <signal.h>
#include <sqlite3.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <thread>

#include "map_store_fixtures.hpp"
#include "test_support.hpp"
#include "tnr/mapping/map_store.hpp"

using namespace tnr::mapping;
using tnr::test::make_map;
using tnr::test::make_map_node;
using tnr::test::same_bits;

namespace {

bool same_pose(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return std::memcmp(a.matrix().data(), b.matrix().data(), 16 * sizeof(double)) == 0;
}

void expect_same_node(const MapNode& a, const MapNode& b) {
  EXPECT_EQ(a.id, b.id);
  EXPECT_EQ(std::memcmp(&a.time_s, &b.time_s, sizeof(double)), 0) << a.id;
  EXPECT_TRUE(same_pose(a.pose, b.pose)) << a.id;
  ASSERT_EQ(a.local_map.size(), b.local_map.size()) << a.id;
  EXPECT_TRUE(same_bits(a.local_map.points(), b.local_map.points())) << a.id;
  EXPECT_TRUE(same_bits(a.local_map.classes(), b.local_map.classes())) << a.id;
  EXPECT_TRUE(same_bits(a.local_map.variances(), b.local_map.variances())) << a.id;
  EXPECT_TRUE(same_bits(a.raw_points, b.raw_points)) << a.id;
}

// Runs SQL on a map file behind the store's back (to forge corruptions a real fault could make).
void tamper(const std::filesystem::path& file, const std::string& sql) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(file.c_str(), &db), SQLITE_OK);
  char* msg = nullptr;
  const int rc = sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &msg);
  EXPECT_EQ(rc, SQLITE_OK) << (msg ? msg : "");
  sqlite3_free(msg);
  sqlite3_close(db);
}

// The file offset of node `points`-sized blob: its header is "TNRN", version, flags, 0, 0, n.
std::size_t find_blob(const std::vector<std::uint8_t>& file, std::uint32_t points) {
  std::uint8_t pattern[12] = {'T', 'N', 'R', 'N', 1, 1, 0, 0};
  std::memcpy(pattern + 8, &points, 4);
  for (std::size_t i = 0; i + sizeof pattern <= file.size(); ++i)
    if (std::memcmp(file.data() + i, pattern, sizeof pattern) == 0) return i;
  return std::string::npos;
}

MapStatus open_status(const std::filesystem::path& p) {
  MapReader r;
  return r.open(p);
}

void expect_refused(const std::filesystem::path& p, const std::string& reason) {
  const MapStatus s = open_status(p);
  EXPECT_FALSE(s.ok()) << p;
  EXPECT_NE(s.error.find(reason), std::string::npos) << "got: " << s.error;
  EXPECT_EQ(s.error.find('\n'), std::string::npos) << "one line: " << s.error;
}

}  // namespace

TEST(MapStore, RoundTripIsBitExact) {
  tnr::test::TempDir dir;
  const auto map = make_map(5, 2000, 300);
  const auto path = dir / "route.tnrmap";
  ASSERT_TRUE(write_map(path, map).ok());
  TopometricMap back;
  const MapStatus s = read_map(path, back);
  ASSERT_TRUE(s.ok()) << s.error;

  const auto& m = back.metadata;
  EXPECT_EQ(m.sensor, map.metadata.sensor);
  EXPECT_EQ(std::memcmp(m.extrinsic.data(), map.metadata.extrinsic.data(), 16 * sizeof(double)), 0);
  EXPECT_EQ(m.icp_config, map.metadata.icp_config);
  EXPECT_EQ(m.elevation_config, map.metadata.elevation_config);
  EXPECT_EQ(m.teach_date, map.metadata.teach_date);
  EXPECT_EQ(m.tnr_version, map.metadata.tnr_version);
  EXPECT_EQ(m.source_captures, map.metadata.source_captures);
  EXPECT_EQ(m.extra, map.metadata.extra);

  ASSERT_EQ(back.nodes.size(), map.nodes.size());
  for (std::size_t i = 0; i < map.nodes.size(); ++i) expect_same_node(back.nodes[i], map.nodes[i]);
  ASSERT_EQ(back.edges.size(), map.edges.size());
  for (std::size_t i = 0; i < map.edges.size(); ++i) {
    EXPECT_EQ(back.edges[i].from, map.edges[i].from);
    EXPECT_EQ(back.edges[i].to, map.edges[i].to);
    EXPECT_TRUE(same_pose(back.edges[i].T_from_to, map.edges[i].T_from_to));
    EXPECT_EQ(std::memcmp(back.edges[i].covariance.data(), map.edges[i].covariance.data(), 36 * sizeof(double)), 0);
  }
}

TEST(MapStore, EmptyMapAndNodesWithoutRawPoints) {
  tnr::test::TempDir dir;
  TopometricMap empty;
  ASSERT_TRUE(write_map(dir / "empty.tnrmap", empty).ok());
  MapReader r;
  ASSERT_TRUE(r.open(dir / "empty.tnrmap").ok());
  EXPECT_TRUE(r.nodes().empty());
  EXPECT_TRUE(r.edges().empty());
  EXPECT_EQ(r.format_version(), kMapFormatVersion);

  TopometricMap one = make_map(1, 0);  // a node with no points at all
  ASSERT_TRUE(write_map(dir / "one.tnrmap", one).ok());
  TopometricMap back;
  ASSERT_TRUE(read_map(dir / "one.tnrmap", back).ok());
  ASSERT_EQ(back.nodes.size(), 1u);
  EXPECT_TRUE(back.nodes[0].local_map.empty());
  EXPECT_TRUE(back.nodes[0].raw_points.empty());
}

TEST(MapStore, IndexWithoutBlobsAndOneNodeDespiteAnotherCorrupt) {
  tnr::test::TempDir dir;
  const auto map = make_map(3, 1000);  // nodes of 1000, 1001, 1002 points
  const auto path = dir / "route.tnrmap";
  ASSERT_TRUE(write_map(path, map).ok());

  auto bytes = tnr::test::read_bytes(path);
  const std::size_t at = find_blob(bytes, 1001);
  ASSERT_NE(at, std::string::npos);
  bytes[at + 40] ^= 0x20;  // one bit, inside node 1's compressed body
  tnr::test::write_bytes(path, bytes);

  MapReader r;
  const MapStatus opened = r.open(path);
  ASSERT_TRUE(opened.ok()) << opened.error;  // open reads the index, not the blobs
  ASSERT_EQ(r.nodes().size(), 3u);
  EXPECT_EQ(r.nodes()[1].points, 1001u);
  EXPECT_TRUE(same_pose(r.nodes()[1].pose, map.nodes[1].pose));
  EXPECT_EQ(r.find(7), nullptr);

  MapNode node;
  MapStatus s = r.load_node(2, node);
  ASSERT_TRUE(s.ok()) << s.error;
  expect_same_node(node, map.nodes[2]);
  s = r.load_node(1, node);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.error.find("node 1"), std::string::npos) << s.error;
  EXPECT_NE(s.error.find("checksum mismatch"), std::string::npos) << s.error;
  s = r.load_node(0, node);  // the reader carries on after a bad node
  ASSERT_TRUE(s.ok()) << s.error;
  expect_same_node(node, map.nodes[0]);
  EXPECT_NE(r.load_node(9, node).error.find("not in the map"), std::string::npos);

  TopometricMap all;
  EXPECT_NE(read_map(path, all).error.find("node 1"), std::string::npos);
}

TEST(MapStore, CorruptFilesAreRefusedWithTheirReason) {
  tnr::test::TempDir dir;
  const auto good = dir / "good.tnrmap";
  ASSERT_TRUE(write_map(good, make_map(4, 3000)).ok());
  const auto bytes = tnr::test::read_bytes(good);
  auto copy = [&](const std::string& name) {
    std::filesystem::copy_file(good, dir / name);
    return dir / name;
  };

  expect_refused(dir / "absent.tnrmap", "cannot read");
  tnr::test::write_text(dir / "text.tnrmap", "this is not a database, it is a text file of some length\n");
  expect_refused(dir / "text.tnrmap", "not an SQLite file");
  tnr::test::write_text(dir / "zero.tnrmap", "");
  expect_refused(dir / "zero.tnrmap", "not an SQLite file");

  for (std::size_t keep : {std::size_t{50}, std::size_t{4096}, bytes.size() / 2, bytes.size() - 1}) {
    const auto p = dir / ("cut" + std::to_string(keep) + ".tnrmap");
    tnr::test::write_bytes(p, std::vector<std::uint8_t>(bytes.begin(), bytes.begin() + static_cast<long>(keep)));
    expect_refused(p, "truncated");
  }

  {
    const auto p = dir / "other.sqlite";
    tamper(p, "CREATE TABLE t(x); INSERT INTO t VALUES(1);");
    expect_refused(p, "not a tnr map: SQLite application_id 0x00000000");
  }
  {
    const auto p = copy("appid.tnrmap");
    tamper(p, "PRAGMA application_id = 1234;");
    expect_refused(p, "application_id 0x000004d2");
  }
  {
    const auto p = copy("future.tnrmap");
    tamper(p, "PRAGMA user_version = 2;");
    expect_refused(p, "map format version 2 is newer than this tnr reads (1)");
  }
  {
    const auto p = copy("edges.tnrmap");
    tamper(p, "UPDATE edges SET to_id = 0 WHERE seq = 1;");
    expect_refused(p, "edges table checksum mismatch");
  }
  {
    const auto p = copy("meta.tnrmap");
    tamper(p, "UPDATE meta SET value = 'ouster' WHERE key = 'sensor';");
    expect_refused(p, "meta table checksum mismatch");
  }
  {
    const auto p = copy("nodes.tnrmap");
    tamper(p, "UPDATE nodes SET time_s = time_s + 1 WHERE id = 2;");
    expect_refused(p, "nodes table checksum mismatch");
  }
  {
    const auto p = copy("unfinished.tnrmap");
    tamper(p, "DELETE FROM checksums;");
    expect_refused(p, "unfinished write");
  }
  {
    // A blob swapped for another node's (valid CRC, wrong place): the index's size check or
    // the point counts catch it when the node is loaded.
    const auto p = copy("swapped.tnrmap");
    tamper(p, "UPDATE node_blobs SET data = (SELECT data FROM node_blobs WHERE id = 0), "
              "crc32 = (SELECT crc32 FROM node_blobs WHERE id = 0) WHERE id = 3;");
    MapReader r;
    ASSERT_TRUE(r.open(p).ok());
    MapNode n;
    const auto s = r.load_node(3, n);
    EXPECT_FALSE(s.ok());
    EXPECT_NE(s.error.find("node 3"), std::string::npos) << s.error;
  }
  EXPECT_TRUE(open_status(good).ok());  // the original was never touched
}

TEST(MapStore, WriterRefusesBadInputAndKeepsTheOldMap) {
  tnr::test::TempDir dir;
  const auto path = dir / "route.tnrmap";
  ASSERT_TRUE(write_map(path, make_map(2, 100)).ok());
  const auto before = tnr::test::read_bytes(path);

  {
    MapWriter w;
    ASSERT_TRUE(w.open(path, MapMetadata{}).ok());
    ASSERT_TRUE(w.add_node(make_map_node(4, 10)).ok());
    const auto dup = w.add_node(make_map_node(4, 10));
    EXPECT_NE(dup.error.find("node 4 written twice"), std::string::npos) << dup.error;
    EXPECT_FALSE(w.commit().ok());
  }
  {
    MapWriter w;
    ASSERT_TRUE(w.open(path, MapMetadata{}).ok());
    ASSERT_TRUE(w.add_node(make_map_node(0, 10)).ok());
    MapEdge e;
    e.from = 0;
    e.to = 5;
    ASSERT_TRUE(w.add_edge(e).ok());
    const auto s = w.commit();
    EXPECT_NE(s.error.find("names a node not in the map"), std::string::npos) << s.error;
  }
  std::filesystem::path temporary;
  {
    MapWriter w;  // dropped without commit: abandoned
    ASSERT_TRUE(w.open(path, MapMetadata{}).ok());
    temporary = w.temporary_path();
    EXPECT_EQ(temporary.parent_path(), path.parent_path());
    EXPECT_TRUE(std::filesystem::exists(temporary));
    ASSERT_TRUE(w.add_node(make_map_node(0, 10)).ok());
  }
  EXPECT_FALSE(std::filesystem::exists(temporary));
  EXPECT_EQ(tnr::test::read_bytes(path), before);
  // Nothing but the map is left in the folder.
  std::size_t files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir.path())) ++files, (void)entry;
  EXPECT_EQ(files, 1u);

  MapWriter w;
  EXPECT_FALSE(w.add_node(make_map_node(0, 1)).ok());  // not open
  EXPECT_FALSE(w.open(dir / "no" / "such" / "folder.tnrmap", MapMetadata{}).ok());
}

TEST(MapStore, KillMidWriteLeavesThePreviousMapIntact) {
  tnr::test::TempDir dir;
  const auto path = dir / "route.tnrmap";
  const auto old_map = make_map(3, 500);
  ASSERT_TRUE(write_map(path, old_map).ok());
  const auto before = tnr::test::read_bytes(path);

  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    // The writer: a big map, node after node, never reaching commit() before it is killed.
    MapWriter w;
    if (!w.open(path, make_map(1, 1).metadata).ok()) _exit(3);
    MapNode node = make_map_node(0, 20000, 5000);
    for (std::uint32_t i = 0; i < 1000000; ++i) {
      node.id = i;
      if (!w.add_node(node).ok()) _exit(4);
    }
    _exit(w.commit().ok() ? 0 : 5);
  }
  // Kill it once its temporary holds several megabytes (SQLite spills its cache to the file).
  std::filesystem::path temporary;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (temporary.empty() && std::chrono::steady_clock::now() < deadline) {
    for (const auto& e : std::filesystem::directory_iterator(dir.path())) {
      std::error_code ec;
      if (e.path().filename().string().starts_with(".route.tnrmap.tmp-") && std::filesystem::file_size(e.path(), ec) > (6u << 20))
        temporary = e.path();
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  kill(child, SIGKILL);
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  ASSERT_FALSE(temporary.empty()) << "the writer never got going";
  EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL) << "the writer finished before it was killed";

  // The previous map: byte for byte as it was, opens, and every node verifies.
  EXPECT_EQ(tnr::test::read_bytes(path), before);
  TopometricMap back;
  const MapStatus s = read_map(path, back);
  ASSERT_TRUE(s.ok()) << s.error;
  ASSERT_EQ(back.nodes.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) expect_same_node(back.nodes[i], old_map.nodes[i]);
  // The left-over temporary is not named like a map and does not open as one.
  EXPECT_TRUE(std::filesystem::exists(temporary));
  EXPECT_NE(temporary.extension(), ".tnrmap");
  const MapStatus t = open_status(temporary);
  EXPECT_FALSE(t.ok());
  EXPECT_FALSE(t.error.empty());

  // And a later write still replaces the map, and clears the killed writer's temporary.
  ASSERT_TRUE(write_map(path, make_map(2, 50)).ok());
  MapReader r;
  ASSERT_TRUE(r.open(path).ok());
  EXPECT_EQ(r.nodes().size(), 2u);
  EXPECT_FALSE(std::filesystem::exists(temporary));
}

// Temporaries are cleared only when their writer is gone: one still writing holds its lock.
TEST(MapStore, ASuccessfulWriteClearsStaleTemporariesButNotALiveWritersOrOtherFiles) {
  tnr::test::TempDir dir;
  const auto path = dir / "route.tnrmap";
  tnr::test::write_text(dir / ".route.tnrmap.tmp-Ab12Cd", "a killed writer's");  // nobody holds it
  tnr::test::write_text(dir / ".route.tnrmap.tmp-notmine", "not tnr's naming");
  tnr::test::write_text(dir / ".other.tnrmap.tmp-Ab12Cd", "another map's");
  MapWriter live;
  ASSERT_TRUE(live.open(path, make_map(1, 1).metadata).ok());
  const std::filesystem::path live_temporary = live.temporary_path();
  ASSERT_TRUE(write_map(path, make_map(2, 50)).ok());
  EXPECT_FALSE(std::filesystem::exists(dir / ".route.tnrmap.tmp-Ab12Cd"));
  EXPECT_TRUE(std::filesystem::exists(live_temporary));
  EXPECT_TRUE(std::filesystem::exists(dir / ".route.tnrmap.tmp-notmine"));
  EXPECT_TRUE(std::filesystem::exists(dir / ".other.tnrmap.tmp-Ab12Cd"));
  // The live writer finishes as if nothing happened.
  ASSERT_TRUE(live.add_node(make_map_node(0, 10, 0)).ok());
  ASSERT_TRUE(live.commit().ok());
  MapReader r;
  ASSERT_TRUE(r.open(path).ok());
  EXPECT_EQ(r.nodes().size(), 1u);
}

TEST(MapStore, RealisticNodeIsCompact) {
  // ~20k classified points a node: seed 000 stored ~1 MB; the goal is well under that.
  tnr::test::TempDir dir;
  const auto path = dir / "route.tnrmap";
  ASSERT_TRUE(write_map(path, make_map(10, 20000)).ok());
  MapReader r;
  ASSERT_TRUE(r.open(path).ok());
  const double per_node = static_cast<double>(r.file_bytes()) / 10.0;
  EXPECT_LT(per_node, 340000.0);   // the 17 bytes a point uncompressed, plus little overhead
  EXPECT_LT(per_node, 1e6 / 3.0);  // "well under" seed 000's ~1 MB
  RecordProperty("bytes_per_node", static_cast<int>(per_node));
}

TEST(MapStore, TheEnvelopesCorridorsComeBackAsWrittenAndDamagedOnesAreRefused) {
  MapMetadata m = make_map(1, 1).metadata;
  EXPECT_EQ(m.to_key_values().count("corridors"), 0u);  // none predicted: nothing written
  m.corridors = {{0, 0.85, 1.0 / 3.0}, {7, 0.0, 2.5}, {9, 1e-9, 0.25}};
  m.corridor_level = 0.9;
  m.corridor_model = "envelope_model.json";
  auto kv = m.to_key_values();
  MapMetadata back;
  std::string error;
  ASSERT_TRUE(MapMetadata::from_key_values(kv, back, error)) << error;
  ASSERT_EQ(back.corridors.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(back.corridors[i].node, m.corridors[i].node);
    EXPECT_TRUE(back.corridors[i].left_m == m.corridors[i].left_m) << i;  // to the bit
    EXPECT_TRUE(back.corridors[i].right_m == m.corridors[i].right_m) << i;
  }
  EXPECT_EQ(back.corridor_level, 0.9);
  EXPECT_EQ(back.corridor_model, "envelope_model.json");
  EXPECT_EQ(back.extra.count("corridors"), 0u);
  EXPECT_EQ(back.extra.count("corridor.level"), 0u);
  for (const char* bad : {"0 1\n", "0 1 -0.5\n", "3 1 1\n2 1 1\n", "1.5 1 1\n", "0 1 nan\n", ""}) {
    auto k = kv;
    k["corridors"] = bad;
    EXPECT_FALSE(MapMetadata::from_key_values(k, back, error)) << bad;
    EXPECT_NE(error.find("corridors"), std::string::npos) << bad;
  }
  for (const char* bad : {"0", "1", "x", "0.5 0.5"}) {
    auto k = kv;
    k["corridor.level"] = bad;
    EXPECT_FALSE(MapMetadata::from_key_values(k, back, error)) << bad;
    EXPECT_NE(error.find("corridor.level"), std::string::npos) << bad;
  }
}

TEST(MapStore, MetadataKeyValuesAndRouteStats) {
  MapMetadata m = make_map(1, 1).metadata;
  auto kv = m.to_key_values();
  EXPECT_EQ(kv.at("sensor"), "velodyne-hdl32e");
  EXPECT_EQ(kv.at("extra.operator"), "test");
  kv["from_a_newer_writer"] = "kept";
  MapMetadata back;
  std::string error;
  ASSERT_TRUE(MapMetadata::from_key_values(kv, back, error)) << error;
  EXPECT_EQ(back.extra.at("from_a_newer_writer"), "kept");
  EXPECT_TRUE(back.taught_path.empty());  // a dense map: its nodes are the route
  EXPECT_EQ(kv.count("taught_path"), 0u);

  // A pruned map's taught route: every double back bit for bit; a damaged one is refused.
  m.taught_path = {{0.1, 1.0 / 3.0}, {-2.5e-7, 1234.5678901234567}, {3.0, -0.0}};
  kv = m.to_key_values();
  ASSERT_TRUE(MapMetadata::from_key_values(kv, back, error)) << error;
  ASSERT_EQ(back.taught_path.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) EXPECT_TRUE(back.taught_path[i] == m.taught_path[i]) << i;
  EXPECT_EQ(back.extra.count("taught_path"), 0u);
  for (const char* bad : {"1 2\n3\n", "1 2\n3 x\n", "1 nan\n"}) {
    kv["taught_path"] = bad;
    EXPECT_FALSE(MapMetadata::from_key_values(kv, back, error)) << bad;
    EXPECT_NE(error.find("taught_path"), std::string::npos);
  }
  kv = m.to_key_values();
  EXPECT_EQ(kv.count("taught_path_spans"), 0u);  // one stretch: not written
  // Its stretches: back as written; indices that are not ascending from 0 inside the path are refused.
  m.taught_path_spans = {0, 2};
  kv = m.to_key_values();
  ASSERT_TRUE(MapMetadata::from_key_values(kv, back, error)) << error;
  EXPECT_EQ(back.taught_path_spans, m.taught_path_spans);
  EXPECT_EQ(back.extra.count("taught_path_spans"), 0u);
  for (const char* bad : {"1\n2\n", "0\n2\n1\n", "0\n0\n", "0\n3\n", "0\n1.5\n", "0\n-1\n", ""}) {
    kv["taught_path_spans"] = bad;
    EXPECT_FALSE(MapMetadata::from_key_values(kv, back, error)) << bad;
    EXPECT_NE(error.find("taught_path_spans"), std::string::npos) << bad;
  }
  m.taught_path_spans.clear();
  kv = m.to_key_values();

  kv["extrinsic"] = "1 2 3";
  EXPECT_FALSE(MapMetadata::from_key_values(kv, back, error));
  EXPECT_NE(error.find("extrinsic"), std::string::npos);
  kv["extrinsic"] = "1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 nan";  // 16 numbers, one not finite
  EXPECT_FALSE(MapMetadata::from_key_values(kv, back, error));

  std::vector<MapEdge> edges(3);
  edges[0].T_from_to.translation() = Eigen::Vector3d(0.2, 0, 0);
  edges[1].T_from_to.translation() = Eigen::Vector3d(0, 0.3, 0.4);
  edges[2].T_from_to.translation() = Eigen::Vector3d(0.1, 0, 0);
  const RouteStats s = route_stats(edges);
  EXPECT_DOUBLE_EQ(s.length_m, 0.8);
  EXPECT_DOUBLE_EQ(s.spacing_min_m, 0.1);
  EXPECT_DOUBLE_EQ(s.spacing_max_m, 0.5);
  EXPECT_NEAR(s.spacing_mean_m, 0.8 / 3, 1e-12);
  EXPECT_EQ(route_stats({}).length_m, 0.0);
}

TEST(MapStore, ACraftedMapWithRightChecksumsButImpossibleContentsIsRefusedNamingTheNodeOrEdge) {
  // The writer keeps what it is given (checksums and all); the reader refuses what no tnr
  // writer makes, so inspect, prune and repeat never start on it.
  tnr::test::TempDir dir;
  const auto refused = [&](TopometricMap m, const std::string& expected) {
    const auto path = dir / "crafted.tnrmap";
    ASSERT_TRUE(write_map(path, m).ok());
    MapReader r;
    const MapStatus s = r.open(path);
    EXPECT_FALSE(s.ok()) << expected;
    EXPECT_NE(s.error.find(expected), std::string::npos) << s.error;
  };
  const TopometricMap good = make_map(3, 50);
  {
    auto m = good;
    m.nodes[1].pose.translation().x() = std::nan("");
    refused(m, "node 1: its pose is not a finite rigid transform");
  }
  {
    auto m = good;
    m.nodes[2].pose.linear() *= 1.5;  // a scale, not a rotation
    refused(m, "node 2: its pose");
  }
  {
    auto m = good;
    m.nodes[0].time_s = std::numeric_limits<double>::infinity();
    refused(m, "node 0: its time is not finite");
  }
  {
    auto m = good;
    m.edges[1].covariance(3, 4) = std::nan("");
    refused(m, "edge 1 -> 2: its covariance holds NaN");
  }
  {
    auto m = good;
    m.edges[0].T_from_to.linear() = -m.edges[0].T_from_to.linear();  // a reflection
    refused(m, "edge 0 -> 1: its transform");
  }
  {
    auto m = good;
    m.edges.push_back(m.edges[0]);
    refused(m, "edge 0 -> 1: written twice");
  }
  {
    auto m = good;
    m.edges[1].to = m.edges[1].from;
    refused(m, "edge 1 -> 1: joins a node to itself");
  }
  // The good map still opens (the check has no false alarm on a real writer's output).
  ASSERT_TRUE(write_map(dir / "good.tnrmap", good).ok());
  MapReader r;
  EXPECT_TRUE(r.open(dir / "good.tnrmap").ok());
}
