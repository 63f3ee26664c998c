// `tnr sim` end to end: the files it writes, their contracts, same seed = same bytes, and the
// evidence the issue asks for: the capture decodes, the base log's odometry follows the ground
// truth, and scans placed into the world by the ground truth lie on the world's surfaces.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "route_sim.hpp"
#include "test_support.hpp"
#include "tnr/drivers/hdl32e_decoder.hpp"
#include "tnr/drivers/hdl32e_driver.hpp"
#include "world.hpp"

using tnr::test::run_tnr;
using tnr::test::TempDir;
using namespace std::chrono_literals;

namespace {

using tnr::test::q;

std::vector<tnr::sim::TruthSample> read_truth(const std::filesystem::path& file) {
  std::ifstream in(file);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "t,x,y,z,roll,pitch,yaw");
  std::vector<tnr::sim::TruthSample> out;
  while (std::getline(in, line)) {
    tnr::sim::TruthSample s;
    char c;
    std::istringstream ss(line);
    ss >> s.t >> c >> s.x >> c >> s.y >> c >> s.z >> c >> s.roll >> c >> s.pitch >> c >> s.yaw;
    out.push_back(s);
  }
  return out;
}

}  // namespace

TEST(TnrSim, WritesTheFourFilesWithTheirContracts) {
  TempDir dir;
  const auto r = run_tnr("sim --world hallway --pass teach --seed 4 --seconds 4 --out " + q(dir.path()) + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* f : {"lidar.pcap", "base.candump", "groundtruth.csv", "meta.json"})
    EXPECT_TRUE(std::filesystem::exists(dir / f)) << f;
  const auto meta = nlohmann::json::parse(tnr::test::read_text(dir / "meta.json"));
  EXPECT_EQ(meta["world"], "hallway");
  EXPECT_EQ(meta["seed"], 4);
  EXPECT_EQ(meta["pass"], "teach");
  EXPECT_EQ(meta["offset"], 0.0);
  ASSERT_EQ(meta["lidar_extrinsic"].size(), 6u);
  const auto truth = read_truth(dir / "groundtruth.csv");
  ASSERT_GT(truth.size(), 4u * 50u);  // >= 50 Hz
  EXPECT_NEAR(truth.back().t - truth.front().t, 4.0, 0.05);

  // The capture decodes: ~10 scans/s at 600 rpm, nothing dropped.
  const auto d = run_tnr("decode " + q(dir / "lidar.pcap") + " --out " + q(dir / "scans") + " --json");
  ASSERT_EQ(d.exit_code, 0) << d.err;
  const auto j = nlohmann::json::parse(d.out);
  EXPECT_EQ(j["dropped"], 0);
  EXPECT_EQ(j["ignored"], 0);
  EXPECT_NEAR(j["scans"].get<double>(), 40.0, 2.0);
  EXPECT_NEAR(j["data_packets"].get<double>(), 4.0 * 1808.4, 10.0);
  EXPECT_GT(j["position_packets"].get<int>(), 100);
  EXPECT_EQ(j["gprmc_invalid"], 0);

  // The base log's odometry follows the ground truth (flat corridor, no slip).
  const auto o = run_tnr("odom " + q(dir / "base.candump") + " --json");
  ASSERT_EQ(o.exit_code, 0) << o.err;
  const auto odom = nlohmann::json::parse(o.out);
  const auto& a = truth.front();
  const auto& b = truth.back();
  const double fx = std::cos(a.yaw) * (b.x - a.x) + std::sin(a.yaw) * (b.y - a.y);
  const double fy = -std::sin(a.yaw) * (b.x - a.x) + std::cos(a.yaw) * (b.y - a.y);
  EXPECT_GT(fx, 1.0);
  EXPECT_NEAR(odom["final"]["x"].get<double>(), fx, 0.05);
  EXPECT_NEAR(odom["final"]["y"].get<double>(), fy, 0.05);
  EXPECT_TRUE(odom["faults"].empty());
}

TEST(TnrSim, TheSameSeedGivesTheSameBytes) {
  TempDir a, b;
  ASSERT_EQ(run_tnr("sim --world forest --pass repeat --offset -0.5 --seed 9 --seconds 1.5 --out " + q(a.path())).exit_code, 0);
  ASSERT_EQ(run_tnr("sim --world forest --pass repeat --offset -0.5 --seed 9 --seconds 1.5 --out " + q(b.path())).exit_code, 0);
  for (const char* f : {"lidar.pcap", "base.candump", "groundtruth.csv", "meta.json"})
    EXPECT_TRUE(tnr::test::read_bytes(a / f) == tnr::test::read_bytes(b / f)) << f;
}

TEST(TnrSim, ScansPlacedByTheGroundTruthLieOnTheWorldsSurfaces) {
  TempDir dir;
  ASSERT_EQ(run_tnr("sim --world terrace --pass teach --seed 2 --seconds 3 --out " + q(dir.path())).exit_code, 0);
  const auto meta = nlohmann::json::parse(tnr::test::read_text(dir / "meta.json"));
  const auto world = tnr::sim::World::load(meta["world_file"].get<std::string>(), 2, 4);
  std::array<double, 6> ext{};
  for (int i = 0; i < 6; ++i) ext[static_cast<std::size_t>(i)] = meta["lidar_extrinsic"][static_cast<std::size_t>(i)];
  auto truth = read_truth(dir / "groundtruth.csv");
  // Linear interpolation of the 100 Hz truth is enough at 0.8 m/s.
  const tnr::sim::Trajectory traj(std::move(truth), tnr::sim::pose_from_xyzrpy(ext));

  auto opened = tnr::drivers::open_lidar_source((dir / "lidar.pcap").string(), {});
  ASSERT_TRUE(opened.source) << opened.error;
  tnr::drivers::DecoderSettings ds;
  ds.min_range_m = 0.5;
  tnr::drivers::Hdl32eDriver driver(*opened.source, ds, tnr::drivers::AssemblerSettings{});
  struct Check final : tnr::drivers::ScanSink {
    const tnr::sim::World* world;
    const tnr::sim::Trajectory* traj;
    std::size_t points = 0, near = 0, scans = 0;
    void on_scan(tnr::fw::Scan& s) override {
      if (!s.info().complete()) return;
      ++scans;
      for (std::size_t i = 0; i < s.size(); i += 7) {  // a sample of each scan
        const tnr::fw::ScanPoint p = s.point(i);
        // Each point at its own time: the pose the lidar had when that laser fired.
        const Eigen::Isometry3d T = traj->lidar_pose(p.time_s);
        const Eigen::Vector3d local(p.x, p.y, p.z);
        tnr::sim::Ray ray{T.translation(), (T.linear() * local).normalized()};
        tnr::sim::Hit hit;
        ++points;
        // People move, so cast at the point's time too.
        if (world->cast(ray, p.time_s, 0.3, 100.0, hit) && std::abs(hit.range - local.norm()) < 0.1) ++near;
      }
    }
  } check;
  check.world = &world;
  check.traj = &traj;
  while (driver.poll(check, 100ms) == tnr::drivers::DriverStep::Scans) {
  }
  ASSERT_GE(check.scans, 25u);
  ASSERT_GT(check.points, 10000u);
  // Noise is 2 cm (1 sd) and a few rays graze edges: nearly all within 10 cm.
  EXPECT_GT(static_cast<double>(check.near) / static_cast<double>(check.points), 0.97);
}

TEST(TnrSim, RefusesBadArguments) {
  TempDir dir;
  EXPECT_EQ(run_tnr("sim --world atlantis --out " + q(dir.path())).exit_code, 2);
  EXPECT_EQ(run_tnr("sim --world hallway --pass teach --offset 1 --out " + q(dir.path())).exit_code, 2);
  EXPECT_EQ(run_tnr("sim --world hallway --pass sideways --out " + q(dir.path())).exit_code, 2);
  EXPECT_EQ(run_tnr("sim --world hallway").exit_code, 2);
}

// The independent npm decoder (@foxglove/velodyne-cloud) reads the simulated capture as tnr
// does. scripts/test.sh installs the package into build/peer when npm is there; without it
// the test is skipped with that reason.
// A world of named routes (seed 002's campus): --route picks the loop, meta.json names it, the
// world's outdoor slip applies unless --slip says otherwise; a route the world lacks is refused.
TEST(TnrSim, TheCampusRouteIsChosenByNameAndItsWheelsSlipUnlessToldOtherwise) {
  TempDir dir;
  auto r = run_tnr("sim --world campus --route outer --seconds 1 --json --out " + (dir / "outer").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["route"], "outer");
  EXPECT_NEAR(j["route_length_m"].get<double>(), 284.0, 0.5);
  EXPECT_DOUBLE_EQ(j["wheel_slip"].get<double>(), 0.02);
  r = run_tnr("sim --world campus --seconds 1 --slip 0 --json --out " + (dir / "inner").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["route"], "inner");  // the first
  EXPECT_NEAR(j["route_length_m"].get<double>(), 188.0, 0.5);
  EXPECT_DOUBLE_EQ(j["wheel_slip"].get<double>(), 0.0);
  r = run_tnr("sim --world campus --route middle --out " + (dir / "x").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("no route named \"middle\" (this world's: inner, outer)"), std::string::npos) << r.err;
}

TEST(TnrSim, TheIndependentNpmDecoderReadsTheCaptureAsTnrDoes) {
  const std::filesystem::path modules = std::filesystem::path(tnr::test::build_dir()) / "peer" / "node_modules";
  if (std::system("command -v node >/dev/null 2>&1") != 0 ||
      !std::filesystem::exists(modules / "@foxglove" / "velodyne-cloud"))
    GTEST_SKIP() << "node or @foxglove/velodyne-cloud not installed in " << modules
                 << " (scripts/test.sh installs it with npm when npm is available)";
  TempDir dir;
  ASSERT_EQ(run_tnr("sim --world forest --pass teach --seconds 0.5 --out " + q(dir.path())).exit_code, 0);
  const std::string cmd = "node '" + std::string(tnr::test::source_dir()) + "/tests/peer/foxglove_decode.mjs' " + q(modules) +
                          " " + q(dir / "lidar.pcap") + " 200 > " + q(dir / "npm.csv");
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  // tnr, per packet, with foxglove's conventions: the block azimuth for every laser, no range limit.
  auto opened = tnr::drivers::open_lidar_source((dir / "lidar.pcap").string(), {});
  ASSERT_TRUE(opened.source);
  tnr::drivers::DecoderSettings ds;
  ds.min_range_m = 0;
  ds.azimuth_interpolation = tnr::drivers::AzimuthInterpolation::None;
  tnr::drivers::Hdl32eDecoder decoder(ds);
  std::ifstream npm(dir / "npm.csv");
  std::string line;
  std::getline(npm, line);
  tnr::drivers::LidarPacket p;
  int packets = 0;
  std::size_t compared = 0;
  std::vector<std::array<double, 5>> theirs;
  std::streampos mark = npm.tellg();
  while (packets < 200 && opened.source->read(p, 0ms) == tnr::drivers::ReadStatus::Packet) {
    if (p.kind != tnr::drivers::LidarPacketKind::Data) continue;
    tnr::fw::Scan scan(1000);
    tnr::drivers::PreparedPacket prepared;
    ASSERT_EQ(decoder.prepare(p.payload(), p.stamp_s, 0, prepared), tnr::drivers::DecodeStatus::Ok);
    for (int s = 0; s < prepared.sequences; ++s) decoder.emit(prepared, s, 0, scan);
    theirs.clear();
    npm.seekg(mark);
    while (std::getline(npm, line)) {
      std::array<double, 7> v{};
      std::istringstream ss(line);
      char c;
      ss >> v[0] >> c >> v[1] >> c >> v[2] >> c >> v[3] >> c >> v[4] >> c >> v[5] >> c >> v[6];
      if (static_cast<int>(v[0]) != packets) break;
      theirs.push_back({v[1], v[2], v[3], v[4], v[5]});
      mark = npm.tellg();
    }
    ASSERT_EQ(theirs.size(), scan.size()) << "packet " << packets;
    for (std::size_t i = 0; i < scan.size(); ++i) {
      ASSERT_NEAR(scan.x()[i], theirs[i][0], 1e-4) << packets << ":" << i;
      ASSERT_NEAR(scan.y()[i], theirs[i][1], 1e-4) << packets << ":" << i;
      ASSERT_NEAR(scan.z()[i], theirs[i][2], 1e-4) << packets << ":" << i;
      ASSERT_EQ(scan.intensity()[i], theirs[i][3]) << packets << ":" << i;
      ASSERT_EQ(scan.laser()[i], theirs[i][4]) << packets << ":" << i;
      ++compared;
    }
    ++packets;
  }
  EXPECT_EQ(packets, 200);
  EXPECT_GT(compared, 200u * 300u);
}
