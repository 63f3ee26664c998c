// The robot server (`tnr sim --serve`) in-process, on a thread, in real time, with real UDP on
// 127.0.0.1 (free ports, so tests run in parallel): the lidar stream decodes at the HDL-32E's
// rate; the robot stands still without commands and moves as a real BaseDriver on the robot
// side commands it; the fault windows (lidar dropout, obstacle, silent controller) do what
// they say. Plus the pieces it is made of: the lidar's streaming emission equals run() byte
// for byte, the truth ring interpolates as a whole trajectory does, timed boxes, the flags.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <functional>
#include <thread>
#include <vector>

#include "test_support.hpp"
#include "hdl32e_sim.hpp"
#include "robot_server.hpp"
#include "route_sim.hpp"
#include "serve_flags.hpp"
#include "tnr/base_settings.hpp"
#include "tnr/firmware_iface/byte_order.hpp"
#include "tnr/drivers/base_driver.hpp"
#include "tnr/drivers/scan_assembler.hpp"
#include "tnr/drivers/slcan_udp_bus.hpp"
#include "tnr/drivers/udp_source.hpp"
#include "truth_ring.hpp"
#include "world.hpp"

namespace {

#if defined(__SANITIZE_ADDRESS__)
constexpr bool kSanitized = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
constexpr bool kSanitized = true;
#else
constexpr bool kSanitized = false;
#endif
#else
constexpr bool kSanitized = false;
#endif

using namespace tnr;
using namespace std::chrono_literals;
constexpr std::uint32_t kLoopback = 0x7F000001;

double utc_now_s() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) * 1e-9;
}

sim::World hallway(std::uint64_t seed = 1) {
  return sim::World::load(std::string(tnr::test::config_dir()) + "/worlds/hallway.yaml", seed, seed * 2 + 1);
}

drivers::BaseDriverConfig base_config(const char* file) {
  return tools::load_base_settings(std::string(tnr::test::config_dir()) + "/" + file).driver;
}
drivers::BaseDriverConfig a300() { return base_config("husky_a300.yaml"); }

// A receiver on two free ports, as `tnr repeat --lidar udp://127.0.0.1:P?position_port=Q` opens.
std::unique_ptr<drivers::UdpSource> lidar_receiver() {
  drivers::UdpSourceConfig c;
  c.sensor_ip = kLoopback;
  c.bind_ip = kLoopback;
  c.data_port = 0;
  c.position_port = 0;
  drivers::UdpOpenResult r = drivers::UdpSource::open(c, "udp://test");
  EXPECT_NE(r.source, nullptr) << r.error;
  return std::move(r.source);
}

// The server on its own thread, its lidar aimed at `lidar`, its base on a free port.
class Served {
 public:
  Served(sim::RobotServerConfig config, const sim::World& world, const drivers::BaseDriverConfig& base = a300())
      : lidar(lidar_receiver()) {
    config.lidar_port = lidar->data_port();
    config.position_port = lidar->position_port();
    config.base_port = 0;
    config.base = base;
    std::string error;
    server = sim::RobotServer::open(world, config, error);
    if (!server) {
      ADD_FAILURE() << error;
      return;
    }
    thread = std::thread([this] { ok = server->run(); });
    for (int i = 0; i < 400 && !server->serving(); ++i) std::this_thread::sleep_for(5ms);
    EXPECT_TRUE(server->serving());
  }
  ~Served() { finish(); }
  void finish() {
    if (server) server->stop();
    if (thread.joinable()) thread.join();
  }
  double since_start(double utc_s) const { return utc_s - server->start_time_s(); }

  std::unique_ptr<drivers::UdpSource> lidar;
  std::unique_ptr<sim::RobotServer> server;
  std::thread thread;
  bool ok = false;
};

struct Received {
  std::vector<drivers::LidarPacket> data, position;
};

double fired_utc_s(const drivers::LidarPacket& p);

// Everything that arrives until a data packet fired `until_s` after the serve started: by
// firing time, so a loaded machine that sends late does not shorten what is compared.
Received receive_until(const Served& s, double until_s, double timeout_s = 10.0) {
  Received r;
  drivers::LidarPacket p;
  const double give_up = utc_now_s() + timeout_s;
  while (utc_now_s() < give_up) {
    if (s.lidar->read(p, 50ms) != drivers::ReadStatus::Packet) continue;
    const bool data = p.kind == drivers::LidarPacketKind::Data;
    (data ? r.data : r.position).push_back(p);
    if (data && s.since_start(fired_utc_s(p)) >= until_s) break;
  }
  return r;
}

// The robot PC's side: the real base driver over slcan+udp, pumped at 50 Hz.
class RobotSide {
 public:
  explicit RobotSide(std::uint16_t port, const drivers::BaseDriverConfig& config = a300()) : driver(config) {
    std::string error;
    bus = drivers::SlcanUdpBus::connect("127.0.0.1", port, error);
    EXPECT_NE(bus, nullptr) << error;
  }
  // Pumps for `seconds`, commanding (v, w) each tick (NaN: no command); `each_tick` after each.
  void pump(double seconds, double v, double w, const std::function<void()>& each_tick = {}) {
    std::array<fw::can::Frame, drivers::BaseDriver::kMaxFramesPerTick> out{};
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    auto next = std::chrono::steady_clock::now();
    drivers::TimedFrame f;
    while (std::chrono::steady_clock::now() < end) {
      const auto wait = std::chrono::duration_cast<std::chrono::milliseconds>(next - std::chrono::steady_clock::now());
      if (bus->read(f, std::max(wait, 0ms)) == drivers::CanReadStatus::Frame) driver.on_frame(f.frame, utc_now_s());
      if (std::chrono::steady_clock::now() < next) continue;
      const double t = utc_now_s();
      if (std::isfinite(v)) driver.command(v, w, t);
      const std::size_t n = driver.tick(t, out);
      for (std::size_t i = 0; i < n; ++i) bus->write(out[i]);
      next += 20ms;
      if (each_tick) each_tick();
    }
  }
  bool start() {
    for (int i = 0; i < 100; ++i) {
      pump(0.02, NAN, 0);
      if (driver.resume(utc_now_s()) == drivers::ResumeStatus::Running) return true;
    }
    return false;
  }

  std::unique_ptr<drivers::SlcanUdpBus> bus;
  drivers::BaseDriver driver;
};

// A packet's firing time (its last firing, or a position packet's send time) from its sensor
// stamp (microseconds past the hour), placed in the hour of its arrival.
double fired_utc_s(const drivers::LidarPacket& p) {
  const bool data = p.kind == drivers::LidarPacketKind::Data;
  const double stamp_us = fw::load_le32(p.bytes.data() + (data ? 1200 : 198));
  const double arrival_us_in_hour = std::fmod(p.stamp_s, 3600.0) * 1e6;
  return p.stamp_s - std::remainder(arrival_us_in_hour - stamp_us, 3600e6) * 1e-6;
}

Eigen::Isometry3d lidar_pose(const sim::TruthSample& truth, const sim::RobotServerConfig& c) {
  return sim::pose_of(truth) * sim::pose_from_xyzrpy(c.lidar_extrinsic);
}

// Decoded points (world frame, the robot standing still) inside the obstacle's volume above
// the floor, split by their packet's arrival: before and after `split_s` since the start.
struct BoxHits {
  std::size_t before = 0, after = 0;
};

class BoxCounter final : public drivers::ScanSink {
 public:
  BoxCounter(const Eigen::Isometry3d& pose, const sim::ObstaclePlacement& o, double split_utc_s)
      : pose_(pose), o_(o), split_(split_utc_s) {}
  void on_scan(fw::Scan& s) override {
    for (std::size_t i = 0; i < s.size(); ++i) {
      const fw::ScanPoint p = s.point(i);
      const Eigen::Vector3d w = pose_ * Eigen::Vector3d(p.x, p.y, p.z);
      const double margin = 0.05;
      if (std::abs(w.x() - o_.x) > 0.5 * o_.size_x + margin || std::abs(w.y() - o_.y) > 0.5 * o_.size_y + margin) continue;
      if (w.z() < 0.15 || w.z() > o_.size_z + margin) continue;  // above the floor, up to the top
      ++(p.time_s < split_ ? hits.before : hits.after);
    }
  }
  BoxHits hits;

 private:
  Eigen::Isometry3d pose_;
  sim::ObstaclePlacement o_;
  double split_;
};

}  // namespace

TEST(RobotServer, StreamsDecodablePacketsAtTheSensorRateAndStandsStillWithoutCommands) {
  sim::RobotServerConfig c;
  c.seconds = 3.0;
  Served s(c, hallway());
  ASSERT_TRUE(s.server);
  const sim::TruthSample start = s.server->truth();
  const Received r = receive_until(s, 2.2);
  ASSERT_GT(r.data.size(), 100u);
  // At the sensor's rate (600 rpm, a packet every 552.96 us), by their firing times, which a
  // loaded machine's scheduling does not move; a packet missing must be one the receiving
  // kernel dropped (a full socket buffer), not one the server did not send.
  const double span = fired_utc_s(r.data.back()) - fired_utc_s(r.data.front());
  std::uint64_t missing = 0;
  for (std::size_t i = 1; i < r.data.size(); ++i) {
    const double periods = (fired_utc_s(r.data[i]) - fired_utc_s(r.data[i - 1])) / 552.96e-6;
    ASSERT_NEAR(periods, std::round(periods), 0.01) << "packet " << i;
    ASSERT_GE(std::round(periods), 1.0);
    missing += static_cast<std::uint64_t>(std::round(periods)) - 1;
  }
  EXPECT_LE(missing, s.lidar->kernel_drops());
  EXPECT_NEAR(static_cast<double>(r.data.size() - 1 + missing) / span, 1808.4, 1.0);
  if (s.lidar->kernel_drops() == 0) {
    EXPECT_NEAR(static_cast<double>(r.position.size()) / span, 198.0, 2.0);
  }
  // Real time on the host clock: packets arrive after their last firing (whose sensor stamp,
  // microseconds past the hour, the receive stamp must agree with), typically 1 ms after
  // (docs/sim_serve.md). Checked loosely: on a test machine with every core busy (several
  // suites at once) the casting falls behind by up to a second; a clock mapped wrong would be
  // early, or hours off.
  std::vector<double> lags_s;
  for (const auto& p : r.data) lags_s.push_back(p.stamp_s - fired_utc_s(p));
  std::sort(lags_s.begin(), lags_s.end());
  EXPECT_GT(lags_s.front(), 0.0);
  // Under AddressSanitizer the ray casting is several times slower; beside other suites it
  // fell 2.5 s behind once (2026-12-18): how far behind is a release build's question there.
  EXPECT_LT(lags_s[lags_s.size() / 2], kSanitized ? 10.0 : 2.0);
  RecordProperty("median_lag_ms", std::to_string(1e3 * lags_s[lags_s.size() / 2]));
  // It decodes: whole revolutions, no packet refused.
  struct Count final : drivers::ScanSink {
    std::size_t scans = 0, points = 0;
    void on_scan(fw::Scan& scan) override { ++scans, points += scan.size(); }
  } count;
  drivers::ScanAssembler assembler(drivers::DecoderSettings{}, drivers::AssemblerSettings{});
  for (const auto& p : r.data) ASSERT_EQ(assembler.push(p.payload(), p.stamp_s, count), drivers::DecodeStatus::Ok);
  EXPECT_GE(count.scans, 18u);
  EXPECT_GT(count.points, 18u * 30000u);
  // No command on the bus: the robot has not moved.
  const sim::TruthSample now = s.server->truth();
  EXPECT_GT(now.t, start.t + 1.5);
  EXPECT_EQ(now.x, start.x);
  EXPECT_EQ(now.y, start.y);
  EXPECT_EQ(now.yaw, start.yaw);
  s.finish();
  EXPECT_TRUE(s.ok) << s.server->error();
  EXPECT_EQ(s.server->totals().distance_m, 0.0);
}

// The A300's Lynx controllers (the default), and the A200's Puma ones (husky_a200.yaml).
class RobotServerBase : public ::testing::TestWithParam<const char*> {};

TEST_P(RobotServerBase, ABaseDriverCommandingHalfAMetrePerSecondForTwoSecondsMovesItAboutAMetreForward) {
  sim::RobotServerConfig c;
  c.seconds = 6.0;
  c.serve_lidar = false;  // the base alone: less for a loaded test machine to schedule
  const drivers::BaseDriverConfig base = base_config(GetParam());
  Served s(c, hallway(), base);
  ASSERT_TRUE(s.server);
  // What is tested is the motion: a hiccup of the test machine must not stop the driver.
  drivers::BaseDriverConfig tolerant = base;
  tolerant.feedback_timeout_s = 0.5;
  RobotSide robot(s.server->base_port(), tolerant);
  ASSERT_TRUE(robot.start()) << "faults " << robot.driver.status().faults;
  const sim::TruthSample a = s.server->truth();
  robot.pump(2.0, 0.5, 0.0);
  robot.pump(0.6, 0.0, 0.0);  // stop, and let the wheels settle
  const sim::TruthSample b = s.server->truth();
  // Forward along the start heading, not sideways, not turned.
  const double forward = (b.x - a.x) * std::cos(a.yaw) + (b.y - a.y) * std::sin(a.yaw);
  const double sideways = -(b.x - a.x) * std::sin(a.yaw) + (b.y - a.y) * std::cos(a.yaw);
  EXPECT_NEAR(forward, 1.0, 0.08);
  EXPECT_NEAR(sideways, 0.0, 0.01);
  EXPECT_NEAR(b.yaw, a.yaw, 0.01);
  // The driver's odometry (from the served feedback) saw the same motion.
  EXPECT_NEAR(robot.driver.odometry().distance_m(), forward, 0.03);
  EXPECT_EQ(robot.driver.status().state, drivers::BaseState::Running);
  s.finish();
  const sim::RobotServerTotals t = s.server->totals();
  EXPECT_GT(t.frames_in, 100u);
  EXPECT_GT(t.frames_out, 500u);
}

INSTANTIATE_TEST_SUITE_P(Protocols, RobotServerBase, ::testing::Values("husky_a300.yaml", "husky_a200.yaml"),
                         [](const auto& info) { return std::string(info.param).substr(6, 4); });

TEST(RobotServer, TheDropoutWindowHoldsNoPackets) {
  sim::RobotServerConfig c;
  c.seconds = 2.0;
  c.lidar_dropout = sim::ServeWindow{0.6, 0.5};
  Served s(c, hallway());
  ASSERT_TRUE(s.server);
  const Received r = receive_until(s, 1.8);
  std::size_t before = 0, inside = 0, after = 0;
  for (const auto* list : {&r.data, &r.position}) {
    for (const auto& p : *list) {
      const double t = s.since_start(fired_utc_s(p));  // the window is on firing time
      // (microsecond stamps: a packet fired on an edge may round to either side)
      if (t < 0.6 + 1e-5) ++before;
      else if (t < 1.1 - 1e-5) ++inside;
      else ++after;
    }
  }
  EXPECT_GT(before, 500u);
  EXPECT_EQ(inside, 0u);
  EXPECT_GT(after, 500u);
  s.finish();
  // 0.5 s of packets at 1808.4 + 198 per second.
  EXPECT_NEAR(static_cast<double>(s.server->totals().packets_withheld), 0.5 * (1808.4 + 198.0), 5.0);
}

TEST(RobotServer, TheObstacleIsSeenWhereItIsPlacedAndIsGoneAfterItIsCleared) {
  sim::RobotServerConfig c;
  c.seconds = 3.0;
  c.obstacle_along_m = 3.0;
  c.obstacle_clear_after_s = 1.2;
  Served s(c, hallway());
  ASSERT_TRUE(s.server);
  ASSERT_TRUE(s.server->obstacle());
  const sim::ObstaclePlacement o = *s.server->obstacle();
  const sim::TruthSample start = s.server->truth();
  // On the route, 3 m ahead of the start.
  EXPECT_NEAR(std::hypot(o.x - start.x, o.y - start.y), 3.0, 1e-6);
  const Received r = receive_until(s, 2.6);
  BoxCounter counter(lidar_pose(start, c), o, s.server->start_time_s() + 1.2);
  drivers::ScanAssembler assembler(drivers::DecoderSettings{}, drivers::AssemblerSettings{});
  for (const auto& p : r.data) {
    const double t = s.since_start(fired_utc_s(p));
    if (t > 1.1 && t < 1.3) continue;  // the revolutions the box leaves in
    assembler.push(p.payload(), fired_utc_s(p), counter);
  }
  assembler.flush(counter);
  EXPECT_GT(counter.hits.before, 500u);
  EXPECT_EQ(counter.hits.after, 0u);
}

TEST(RobotServer, ABaseFaultSilencesThatNodeAndTheDriverReportsItWithinTwoTenthsOfASecond) {
  sim::RobotServerConfig c;
  c.seconds = 4.0;
  c.base_fault = sim::ServeBaseFault{1.5, 1};  // FL, node 102
  c.serve_lidar = false;
  Served s(c, hallway());
  ASSERT_TRUE(s.server);
  RobotSide robot(s.server->base_port());
  ASSERT_TRUE(robot.start());
  ASSERT_LT(s.since_start(utc_now_s()), 1.3) << "the driver took too long to start";
  // A fault before the injection is the loaded test machine's stall, not the one tested:
  // resumed (and counted), as an operator would.
  double fault_at = -1;
  int stalls = 0;
  robot.pump(2.0 - s.since_start(utc_now_s()), 0.0, 0.0, [&] {
    if (fault_at >= 0 || robot.driver.status().state != drivers::BaseState::Fault) return;
    const double t = s.since_start(utc_now_s());
    if (t >= 1.5) fault_at = t;
    else if (robot.driver.resume(utc_now_s()) == drivers::ResumeStatus::Running) ++stalls;
  });
  EXPECT_LE(stalls, 2);
  ASSERT_GT(fault_at, 0) << "no fault reported";
  EXPECT_GE(fault_at, 1.5);
  EXPECT_LT(fault_at, 1.7);
  EXPECT_TRUE(robot.driver.status().faults & drivers::kFaultFeedbackLost);
  EXPECT_FALSE(robot.driver.status().nodes[0].last_feedback_s < robot.driver.status().nodes[1].last_feedback_s);
  EXPECT_TRUE(s.server->totals().base_fault_applied);
}

TEST(RobotServer, OffsetStartIsBesideTheTaughtStartFacingAlongTheRoute) {
  const sim::World world = hallway();
  sim::RobotServerConfig c;
  c.seconds = 0.5;
  c.start_offset_m = 0.5;
  Served left(c, world);
  ASSERT_TRUE(left.server);
  const sim::TruthSample t = left.server->truth();
  const auto& r = world.route();
  const double yaw = std::atan2(r[1].y - r[0].y, r[1].x - r[0].x);  // a straight first leg
  EXPECT_NEAR(t.yaw, yaw, 1e-9);
  EXPECT_NEAR(t.x, r[0].x - 0.5 * std::sin(yaw), 1e-9);
  EXPECT_NEAR(t.y, r[0].y + 0.5 * std::cos(yaw), 1e-9);
}

// --- the pieces ------------------------------------------------------------------------------

namespace {

struct Route {
  sim::World world = hallway(3);
  sim::RouteSimResult result;
  Route() {
    sim::RouteSimConfig rc;
    rc.seconds = 1.5;
    result = sim::simulate_route(world, rc, a300(), [](const fw::can::Frame&, double) {});
  }
};

bool same(const drivers::LidarPacket& a, const drivers::LidarPacket& b) {
  return a.kind == b.kind && a.stamp_s == b.stamp_s && a.size == b.size && a.source_ip == b.source_ip &&
         a.dest_port == b.dest_port && std::equal(a.bytes.begin(), a.bytes.begin() + a.size, b.bytes.begin());
}

}  // namespace

TEST(Hdl32eStreaming, EmittingInStepsGivesTheBytesOfOneRun) {
  const Route route;
  const sim::SensorTrajectory& traj = *route.result.trajectory;
  for (const bool dual : {false, true}) {
    SCOPED_TRACE(dual ? "dual" : "strongest");
    sim::LidarSimConfig lc;
    lc.dual_return = dual;
    lc.seed = 7;
    std::vector<drivers::LidarPacket> whole, steps;
    sim::Hdl32eSim a(lc, route.world);
    a.run(traj, [&](const drivers::LidarPacket& p) { whole.push_back(p); });
    // Steps of uneven length, some shorter than a packet, some ending exactly on a firing.
    sim::Hdl32eSim b(lc, route.world);
    b.begin(traj.start_s());
    double t = traj.start_s();
    for (int i = 0; t < traj.end_s(); ++i) {
      t = std::min(traj.end_s(), t + (i % 3 == 0 ? 0.0001 : i % 3 == 1 ? 0.001 : 0.01377));
      b.emit_until(traj, t, [&](const drivers::LidarPacket& p) { steps.push_back(p); });
    }
    ASSERT_EQ(steps.size(), whole.size());
    for (std::size_t i = 0; i < whole.size(); ++i) ASSERT_TRUE(same(steps[i], whole[i])) << "packet " << i;
    EXPECT_EQ(b.data_packets(), a.data_packets());
    EXPECT_EQ(b.position_packets(), a.position_packets());
  }
}

TEST(TruthRing, InterpolatesAsTheWholeTrajectoryAndKeepsTheRecentPast) {
  const Route route;
  const sim::Trajectory& traj = *route.result.trajectory;
  const auto& samples = traj.samples();
  sim::TruthRing ring(500, sim::pose_from_xyzrpy({0.05, 0, 0.62, 0, 0, 0}));
  std::size_t pushed = 0;
  for (; pushed < 400; ++pushed) ring.push(samples[pushed]);
  for (double t = samples[0].t; t < samples[399].t; t += 0.000137)
    ASSERT_TRUE(ring.lidar_pose(t).isApprox(traj.lidar_pose(t), 1e-12)) << t - samples[0].t;
  for (; pushed < samples.size(); ++pushed) ring.push(samples[pushed]);
  EXPECT_EQ(ring.size(), 500u);
  EXPECT_EQ(ring.start_s(), samples[samples.size() - 500].t);
  EXPECT_EQ(ring.end_s(), samples.back().t);
  for (double t = ring.start_s(); t < ring.end_s(); t += 0.000291)
    ASSERT_TRUE(ring.lidar_pose(t).isApprox(traj.lidar_pose(t), 1e-12));
  // Before what it holds: the oldest pose it has, as a trajectory holds its ends.
  EXPECT_TRUE(ring.base_pose(samples[0].t).isApprox(sim::pose_of(samples[samples.size() - 500]), 1e-12));
}

TEST(SimWorld, ATimedBoxIsSeenOnlyInItsWindowAndOnlyByItsOwnCopy) {
  const sim::World plain = hallway();
  sim::World world = plain;
  const auto& r = plain.route();
  sim::TimedBox box;
  box.center = {r[0].x + 3.0, r[0].y, 0.5};
  box.half_size = {0.3, 0.3, 0.5};
  box.from_s = 10.0;
  box.until_s = 20.0;
  world.add_box(box);
  EXPECT_EQ(world.box_count(), 1u);
  EXPECT_EQ(plain.box_count(), 0u);
  EXPECT_EQ(world.surface_count(), plain.surface_count() + 1);
  sim::Ray ray;
  ray.origin = {r[0].x, r[0].y, 0.5};
  ray.direction = Eigen::Vector3d(r[1].x - r[0].x, r[1].y - r[0].y, 0).normalized();
  ASSERT_GT(ray.direction.x(), 0.99);  // the hallway's first leg runs along +x
  sim::Hit hit;
  ASSERT_TRUE(world.cast(ray, 15.0, 0.1, 100.0, hit));
  EXPECT_NEAR(hit.range, 2.7, 1e-9);
  EXPECT_EQ(hit.surface, plain.surface_count());
  for (const double t : {5.0, 20.0}) {
    ASSERT_TRUE(world.cast(ray, t, 0.1, 100.0, hit));
    EXPECT_GT(hit.range, 2.8) << t;
  }
  ASSERT_TRUE(plain.cast(ray, 15.0, 0.1, 100.0, hit));
  EXPECT_GT(hit.range, 2.8);
}

TEST(ServeFlags, RefuseNanNegativeAndMalformedValues) {
  std::string error;
  const std::array<std::uint8_t, 4> nodes = {101, 102, 103, 104};
  EXPECT_EQ(sim::parse_non_negative("2.5", "--x", error), 2.5);
  for (const char* bad : {"nan", "NaN", "-1", "inf", "", "1s", " 1", "+1"}) {
    error.clear();
    EXPECT_FALSE(sim::parse_non_negative(bad, "--obstacle-at", error)) << bad;
    EXPECT_NE(error.find("--obstacle-at"), std::string::npos) << error;
  }
  EXPECT_EQ(sim::parse_finite("-0.5", "--start-offset", error), -0.5);
  EXPECT_FALSE(sim::parse_finite("nan", "--start-offset", error));

  const auto w = sim::parse_window("10:2.5", "--lidar-dropout", error);
  ASSERT_TRUE(w);
  EXPECT_EQ(w->from_s, 10.0);
  EXPECT_EQ(w->length_s, 2.5);
  for (const char* bad : {"10", "10:", ":2", "10:0", "-1:2", "10:nan", "a:b", "1:2:3"})
    EXPECT_FALSE(sim::parse_window(bad, "--lidar-dropout", error)) << bad;

  const auto by_wheel = sim::parse_base_fault("3:2", nodes, "--base-fault", error);
  ASSERT_TRUE(by_wheel);
  EXPECT_EQ(by_wheel->at_s, 3.0);
  EXPECT_EQ(by_wheel->wheel, 2u);
  const auto by_node = sim::parse_base_fault("0.5:104", nodes, "--base-fault", error);
  ASSERT_TRUE(by_node);
  EXPECT_EQ(by_node->wheel, 3u);
  for (const char* bad : {"3", "3:", "3:4", "3:105", "nan:1", "-1:1", "3:-1", "3:x"})
    EXPECT_FALSE(sim::parse_base_fault(bad, nodes, "--base-fault", error)) << bad;
}
