// The closed loop (issue 14): the runtime of `tnr repeat --drive` drives the simulated Husky,
// served in-process by sim::RobotServer over the robot's own transports (the HDL-32E's UDP
// stream and the A300's motor bus as slcan over UDP, both on 127.0.0.1), in real time. The
// simulator's ground truth judges: the route completed on the taught path at the offset asked
// for, and each safety rule stopping the robot when its fault is injected.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <thread>

#include "robot_server.hpp"
#include "runtime/closed_loop_repeat.hpp"
#include "test_support.hpp"
#include "tnr/base_bus.hpp"
#include "tnr/map_sources.hpp"
#include "tnr/mapping/map_store.hpp"
#include "world.hpp"

namespace {

namespace fs = std::filesystem;
using tnr::runtime::StopReason;

struct Truth {
  std::vector<double> t;
  std::vector<Eigen::Vector2d> xy;
};

Truth read_truth(const fs::path& csv) {
  Truth out;
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    std::istringstream s(line);
    double v[7];
    char comma;
    s >> v[0];
    for (int i = 1; i < 7; ++i) s >> comma >> v[i];
    out.t.push_back(v[0]);
    out.xy.emplace_back(v[1], v[2]);
  }
  return out;
}

// A hallway taught once (sim + teach + prune through the CLI, as a user would), shared by the tests.
class ClosedLoop : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new tnr::test::TempDir();
    const std::string d = dir_->path().string();
    ASSERT_EQ(tnr::test::run_tnr("sim --world hallway --pass teach --seconds 12 --out " + d + "/teach").exit_code, 0);
    ASSERT_EQ(tnr::test::run_tnr("teach --lidar " + d + "/teach/lidar.pcap --base " + d + "/teach/base.candump --out " + d +
                                 "/dense.tnrmap").exit_code, 0);
    const auto p = tnr::test::run_tnr("prune " + d + "/dense.tnrmap -o " + d + "/pruned.tnrmap --samples 6 --threads 2");
    ASSERT_EQ(p.exit_code, 0) << p.err;
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }

  struct Run {
    tnr::runtime::ClosedLoopResult result;
    Truth served;         // the served robot's true base track
    Truth taught;         // the teach pass's
    tnr::sim::RobotServerTotals totals;
    std::optional<tnr::sim::ObstaclePlacement> obstacle;
    double serve_start_s = 0;
  };

  // Serves the hallway and drives it; `tweak` adjusts the serve's faults and the drive settings.
  template <class Tweak>
  Run drive(const std::string& name, double offset_m, Tweak tweak) {
    Run run;
    const fs::path out = dir_->path() / name;
    auto settings = tnr::tools::load_pass_settings("", "", "");
    tnr::sim::RobotServerConfig sc;
    sc.seconds = 60;
    sc.out_dir = out.string();
    sc.base = settings.base.driver;
    sc.lidar_extrinsic = settings.base.lidar_extrinsic;
    sc.base_port = 0;
    sc.lidar_port = free_port();
    sc.position_port = 0;  // none: the localiser does not need them
    tnr::runtime::ClosedLoopOptions options;
    options.drive = settings.teach_repeat.drive;
    options.offset_m = offset_m;
    tweak(sc, options);
    const fs::path world_file = fs::path(tnr::test::config_dir()) / "worlds" / "hallway.yaml";
    sc.world_file = world_file.string();
    const auto world = tnr::sim::World::load(world_file, sc.seed, sc.seed * 2 + 1);
    std::string error;
    auto server = tnr::sim::RobotServer::open(world, sc, error);
    EXPECT_TRUE(server) << error;
    if (!server) return run;
    std::thread serving([&] { server->run(); });

    tnr::mapping::MapReader reader;
    EXPECT_TRUE(reader.open(dir_->path() / "pruned.tnrmap").ok());
    auto& s = settings.teach_repeat;
    s.repeat.acquire_y_m = 0.75;
    Eigen::Isometry3d base_from_sensor;
    base_from_sensor.matrix() = reader.metadata().extrinsic;
    tnr::tools::StoreMapSource source(reader);
    const tnr::loc::TaughtPath path(tnr::mapping::taught_route(reader), reader.metadata().taught_path_spans);
    tnr::loc::RepeatLocaliser localiser(s.repeat, s.icp.icp, s.local_map, s.elevation, base_from_sensor,
                                        tnr::drivers::scan_capacity_for(settings.lidar.assembler), source, path);
    EXPECT_TRUE(localiser.start(error)) << error;
    auto bus = tnr::tools::open_base_bus(server->base_uri(), settings.base, 0);
    EXPECT_TRUE(bus.bus) << bus.error;
    std::vector<Eigen::Vector2d> node_xy;
    std::vector<double> node_t;
    for (const auto& n : reader.nodes()) {
      node_xy.emplace_back(n.pose.translation().head<2>());
      node_t.push_back(n.time_s);
    }
    options.robot_height_m = s.elevation.robot_height_m;
    tnr::runtime::ClosedLoopRepeat loop(options, localiser, path, tnr::runtime::taught_speed_profile(path, node_xy, node_t),
                                        base_from_sensor);
    run.result = loop.run(server->lidar_uri(), settings.lidar, *bus.bus, settings.base.driver, {}, {});
    for (const auto& st : run.result.stops)
      std::printf("stop at %.2f s: %s (causes %x) for %.2f s\n", st.t_s - server->start_time_s(), to_string(st.reason),
                  st.causes, st.duration_s);
    run.serve_start_s = server->start_time_s();
    server->stop();
    serving.join();
    run.totals = server->totals();
    run.obstacle = server->obstacle();
    run.served = read_truth(out / "groundtruth.csv");
    run.taught = read_truth(dir_->path() / "teach" / "groundtruth.csv");
    return run;
  }

  static std::uint16_t free_port() {
    static std::uint16_t next = static_cast<std::uint16_t>(24000 + (::getpid() % 500) * 20);
    return next += 2;
  }

  // The served track's signed offset from the taught pass's true track, while driving.
  static std::vector<double> offsets(const Run& r, double from_along_m = 0.5) {
    const tnr::loc::TaughtPath taught(r.taught.xy);
    std::vector<double> out;
    double along = 0;
    for (std::size_t i = 1; i < r.served.xy.size(); ++i) {
      if ((r.served.xy[i] - r.served.xy[i - 1]).norm() < 1e-5) continue;  // standing
      const auto at = taught.locate_near(r.served.xy[i], along);
      along = at.along_track;
      if (along > from_along_m && along < taught.length() - 0.3) out.push_back(at.cross_track);
    }
    return out;
  }

  static tnr::test::TempDir* dir_;
};

tnr::test::TempDir* ClosedLoop::dir_ = nullptr;

TEST_F(ClosedLoop, DrivesTheTaughtHallwayToItsEndHalfAMetreLeftOfItWithoutAllocating) {
  const Run r = drive("offset", 0.5, [](auto&, auto&) {});
  ASSERT_TRUE(r.result.error.empty()) << r.result.error;
  EXPECT_TRUE(r.result.control.completed);
  EXPECT_TRUE(r.result.stops.empty());
  const auto all = offsets(r);
  for (std::size_t i = 0; i < all.size(); i += 40) std::printf("%.3f ", all[i]);
  std::printf("\n");
  const auto off = offsets(r, 2.5);  // the robot sets off on the taught path and moves out
  ASSERT_GT(off.size(), 100u);
  double sum = 0, worst = 0;
  for (const double o : off) {
    sum += o;
    worst = std::max(worst, std::abs(o - 0.5));
  }
  const double mean = sum / static_cast<double>(off.size());
  std::printf("true offset: mean %.3f m, max |error| %.3f m over %zu samples\n", mean, worst, off.size());
  EXPECT_NEAR(mean, 0.5, 0.05);
  EXPECT_LT(worst, 0.15);
  EXPECT_GE(r.result.command_hz, 49.0);
  EXPECT_TRUE(r.result.control.allocations_counted);
  EXPECT_EQ(r.result.control.allocations_after_start, 0u);
  EXPECT_EQ(r.result.perception_allocations_after_start, 0u);
}

TEST_F(ClosedLoop, AskedForHalfAMetreItKeepsInsideTheEnvelopesNarrowerCorridorsAndStopsForNone) {
  // The map's envelope (seed 001): the nodes of the first 4 m 0.3 m wide on the left, the rest
  // 1 m. With the tracker's 0.1 m margin the robot drives 0.2 m left there, then 0.5 m; the
  // off-path rule (0.75 m without an envelope) follows the corridors too.
  tnr::mapping::MapReader reader;
  ASSERT_TRUE(reader.open(dir_->path() / "pruned.tnrmap").ok());
  const tnr::loc::TaughtPath map_path(tnr::mapping::taught_route(reader), reader.metadata().taught_path_spans);
  const std::size_t n = reader.nodes().size();
  std::size_t narrow = 0;  // the first node 4 m or more along: wide from there on
  while (narrow < n && map_path.locate(reader.nodes()[narrow].pose.translation().head<2>()).along_track < 4.0) ++narrow;
  ASSERT_LT(narrow, n);
  std::vector<tnr::runtime::NodeCorridor> corridors(n, {1.0, 1.0});
  for (std::size_t i = 0; i < narrow; ++i) corridors[i] = {0.3, 1.0};
  const Run r = drive("corridor", 0.5, [&](auto&, auto& options) {
    options.corridors = corridors;
    options.tracker_margin_m = 0.1;
  });
  ASSERT_TRUE(r.result.error.empty()) << r.result.error;
  EXPECT_TRUE(r.result.control.completed);
  EXPECT_TRUE(r.result.stops.empty());
  // Where the narrow stretch ends on the taught pass's true track (the map frame is the teach
  // pass's start, as the truth's is, to centimetres).
  const tnr::loc::TaughtPath taught(r.taught.xy);
  const double boundary = taught.locate(reader.nodes()[narrow].pose.translation().head<2>()).along_track;
  const auto mean_offset = [&](double from, double to) {
    double sum = 0;
    int count = 0;
    double along = 0;
    for (std::size_t i = 1; i < r.served.xy.size(); ++i) {
      if ((r.served.xy[i] - r.served.xy[i - 1]).norm() < 1e-5) continue;
      const auto at = taught.locate_near(r.served.xy[i], along);
      along = at.along_track;
      if (along > from && along < to) sum += at.cross_track, ++count;
    }
    return count > 20 ? sum / count : NAN;
  };
  std::printf("narrow stretch ends %.2f m along of %.2f m\n", boundary, taught.length());
  ASSERT_GT(boundary, 3.0);
  EXPECT_NEAR(mean_offset(2.0, boundary - 0.2), 0.2, 0.05);
  EXPECT_NEAR(mean_offset(boundary + 2.5, taught.length() - 0.3), 0.5, 0.05);
}

TEST_F(ClosedLoop, ASilentLidarStopsTheRobotWhichResumesOnceItRelocalisesAndCompletes) {
  const Run r = drive("dropout", 0.0, [](auto& sc, auto&) { sc.lidar_dropout = tnr::sim::ServeWindow{5.0, 1.0}; });
  ASSERT_TRUE(r.result.error.empty()) << r.result.error;
  ASSERT_GE(r.result.stops.size(), 1u);
  const auto& stop = r.result.stops.front();
  EXPECT_EQ(stop.reason, StopReason::LidarSilent);
  EXPECT_LE(stop.t_s - (r.serve_start_s + 5.0), 0.3);
  EXPECT_GT(stop.duration_s, 1.0);
  EXPECT_TRUE(r.result.control.completed);
}

TEST_F(ClosedLoop, AnObstacleOnThePathStopsTheRobotShortOfItUntilItIsCleared) {
  const Run r = drive("obstacle", 0.0, [](auto& sc, auto&) {
    sc.obstacle_along_m = 5.0;
    sc.obstacle_clear_after_s = 14.0;
  });
  ASSERT_TRUE(r.obstacle);
  ASSERT_GE(r.result.stops.size(), 1u);
  EXPECT_EQ(r.result.stops.front().reason, StopReason::Obstacle);
  // The closest the robot's front came to the box's near side.
  double clearance = 1e9;
  const Eigen::Vector2d box(r.obstacle->x, r.obstacle->y);
  for (std::size_t i = 0; i < r.served.t.size(); ++i)
    if (r.served.t[i] < r.serve_start_s + 14.0)
      clearance = std::min(clearance, (r.served.xy[i] - box).norm() - 0.5 - 0.5 * r.obstacle->size_x);
  std::printf("clearance %.2f m\n", clearance);
  EXPECT_GE(clearance, 0.3);
  EXPECT_TRUE(r.result.control.completed);
}

TEST_F(ClosedLoop, ASilentControllerStopsTheRobotForGood) {
  const Run r = drive("base_fault", 0.0, [](auto& sc, auto&) { sc.base_fault = tnr::sim::ServeBaseFault{5.0, 1}; });
  ASSERT_GE(r.result.stops.size(), 1u);
  EXPECT_EQ(r.result.stops.front().reason, StopReason::BaseFault);
  EXPECT_LE(r.result.stops.front().t_s - (r.serve_start_s + 5.0), 0.2);
  EXPECT_FALSE(r.result.control.completed);
  EXPECT_TRUE(r.totals.base_fault_applied);
}

TEST_F(ClosedLoop, StartingOneAndAHalfMetresOffThePathItNeverLocalisesAndNeverMoves) {
  const Run r = drive("far", 0.0, [](auto& sc, auto& options) {
    sc.start_offset_m = 1.5;
    options.drive.acquire_timeout_s = 4.0;
  });
  EXPECT_TRUE(r.result.control.never_localised);
  EXPECT_FALSE(r.result.control.completed);
  ASSERT_FALSE(r.served.xy.empty());
  EXPECT_LT((r.served.xy.back() - r.served.xy.front()).norm(), 0.01);
}

}  // namespace
