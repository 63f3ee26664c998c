// `tnr inspect MAP [--json] [--nodes NODES.csv]`: the figures match the map written, the nodes'
// poses come out as written, a corrupt map exits 2 with its reason on one line.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>
#include <sstream>

#include "../unit/map_store_fixtures.hpp"
#include "test_support.hpp"
#include "tnr/mapping/map_store.hpp"

using namespace tnr::mapping;

namespace {

// Three edges of 0.2, 0.5 and 0.1 m: route 0.8 m, spacing mean 0.2667, min 0.1, max 0.5.
TopometricMap three_edge_map() {
  TopometricMap m = tnr::test::make_map(4, 800);
  const Eigen::Vector3d steps[] = {{0.2, 0, 0}, {0, 0.3, 0.4}, {0.1, 0, 0}};
  for (int i = 0; i < 3; ++i) m.edges[static_cast<std::size_t>(i)].T_from_to.translation() = steps[i];
  return m;
}

}  // namespace

TEST(InspectCli, JsonFiguresMatchTheMap) {
  tnr::test::TempDir dir;
  const auto path = dir / "route.tnrmap";
  ASSERT_TRUE(write_map(path, three_edge_map()).ok());
  const auto r = tnr::test::run_tnr("inspect " + path.string() + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("nodes"), 4);
  EXPECT_EQ(j.at("edges"), 3);
  EXPECT_NEAR(j.at("route_length_m").get<double>(), 0.8, 1e-12);
  EXPECT_NEAR(j.at("spacing_mean_m").get<double>(), 0.8 / 3, 1e-12);
  EXPECT_NEAR(j.at("spacing_min_m").get<double>(), 0.1, 1e-12);
  EXPECT_NEAR(j.at("spacing_max_m").get<double>(), 0.5, 1e-12);
  const auto bytes = std::filesystem::file_size(path);
  EXPECT_EQ(j.at("file_bytes").get<std::uint64_t>(), bytes);
  EXPECT_NEAR(j.at("bytes_per_node").get<double>(), static_cast<double>(bytes) / 4.0, 1e-9);
  EXPECT_EQ(j.at("points").get<std::uint64_t>(), 800u + 801 + 802 + 803);
  const auto& meta = j.at("metadata");
  EXPECT_EQ(meta.at("sensor"), "velodyne-hdl32e");
  EXPECT_EQ(meta.at("teach_date"), "2026-12-14T10:31:00Z");
  EXPECT_EQ(meta.at("config.icp"), "icp:\n  max_iterations: 30\n  trim_ratio: 0.9\n");
  EXPECT_EQ(meta.at("extra.operator"), "test");
}

TEST(InspectCli, TextOutput) {
  tnr::test::TempDir dir;
  const auto path = dir / "route.tnrmap";
  ASSERT_TRUE(write_map(path, three_edge_map()).ok());
  const auto r = tnr::test::run_tnr("inspect " + path.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("4 nodes, 3 edges"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("route 0.8 m"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("teach_date: 2026-12-14T10:31:00Z"), std::string::npos) << r.out;
}

TEST(InspectCli, CorruptMapExitsTwoWithTheReason) {
  tnr::test::TempDir dir;
  const auto path = dir / "route.tnrmap";
  ASSERT_TRUE(write_map(path, three_edge_map()).ok());
  auto bytes = tnr::test::read_bytes(path);
  // Node 2's blob (802 points): flip a byte in its body. Open succeeds; inspect verifies blobs.
  std::uint8_t pattern[12] = {'T', 'N', 'R', 'N', 1, 1, 0, 0};
  const std::uint32_t n = 802;
  std::memcpy(pattern + 8, &n, 4);
  std::size_t at = 0;
  while (at + 12 <= bytes.size() && std::memcmp(bytes.data() + at, pattern, 12) != 0) ++at;
  ASSERT_LT(at + 12, bytes.size());
  bytes[at + 30] ^= 0x01;
  tnr::test::write_bytes(path, bytes);
  auto r = tnr::test::run_tnr("inspect " + path.string() + " --json");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(r.out.empty()) << r.out;
  EXPECT_NE(r.err.find("node 2"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("checksum mismatch"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << "one line: " << r.err;

  bytes.resize(bytes.size() / 2);
  tnr::test::write_bytes(path, bytes);
  r = tnr::test::run_tnr("inspect " + path.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("truncated"), std::string::npos) << r.err;

  tnr::test::write_text(dir / "notes.txt", "not a map\n");
  r = tnr::test::run_tnr("inspect " + (dir / "notes.txt").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("not an SQLite file"), std::string::npos) << r.err;

  r = tnr::test::run_tnr("inspect " + (dir / "absent.tnrmap").string());
  EXPECT_EQ(r.exit_code, 2);
  r = tnr::test::run_tnr("inspect");
  EXPECT_EQ(r.exit_code, 2);
}

TEST(InspectCli, NodesCsvHasEachNodesTimeAndPoseAsGroundTruthWritesThem) {
  tnr::test::TempDir dir;
  TopometricMap m = three_edge_map();
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = (Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(-0.2, Eigen::Vector3d::UnitX())).toRotationMatrix();
  T.translation() = Eigen::Vector3d(1.25, -2.5, 0.75);
  m.nodes[2].pose = T;
  m.nodes[2].time_s = 1767225612.123456789;
  ASSERT_TRUE(write_map(dir / "m.tnrmap", m).ok());
  const auto r = tnr::test::run_tnr("inspect " + (dir / "m.tnrmap").string() + " --nodes " + (dir / "nodes.csv").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::istringstream in(tnr::test::read_text(dir / "nodes.csv"));
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "id,t,x,y,z,roll,pitch,yaw");
  std::vector<std::string> rows;
  while (std::getline(in, line)) rows.push_back(line);
  ASSERT_EQ(rows.size(), 4u);
  std::vector<double> v;
  std::istringstream f(rows[2]);
  for (std::string cell; std::getline(f, cell, ',');) v.push_back(std::stod(cell));
  ASSERT_EQ(v.size(), 8u);
  EXPECT_EQ(v[0], m.nodes[2].id);
  EXPECT_NEAR(v[1], 1767225612.123456789, 1e-6);  // the record clock, to the microsecond at least
  EXPECT_NEAR(v[2], 1.25, 1e-6);
  EXPECT_NEAR(v[3], -2.5, 1e-6);
  EXPECT_NEAR(v[4], 0.75, 1e-6);
  EXPECT_NEAR(v[5], -0.2, 1e-6);  // roll, pitch, yaw: R = Rz(yaw) Ry(pitch) Rx(roll)
  EXPECT_NEAR(v[6], 0.1, 1e-6);
  EXPECT_NEAR(v[7], 0.3, 1e-6);
  const auto bad = tnr::test::run_tnr("inspect " + (dir / "m.tnrmap").string() + " --nodes " + (dir / "no/such/dir/n.csv").string());
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.err.find("n.csv"), std::string::npos) << bad.err;
}
