// TeachMapper and RepeatLocaliser in-process on a simulated hallway pass: the real decode
// path (pcap -> HDL-32E driver -> scans), the ground truth as odometry, teach into an in-memory
// map, repeat against it. Checks what the robot relies on: nodes at the configured spacing,
// the repeat pose against the truth, node switching, and no allocation per scan.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>

#include "alloc_counter.hpp"
#include "sim_pass.hpp"
#include "test_support.hpp"
#include "tnr/localisation/repeat_localiser.hpp"
#include "tnr/localisation/teach_mapper.hpp"
#include "tnr/teach_repeat_settings.hpp"

namespace {

using namespace tnr;

using Pass = test::SimPass;
using test::MemoryMap;

Eigen::Isometry3d base_from_sensor() { return test::sim_base_from_sensor(); }

class TeachRepeat : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new test::TempDir();
    // A short hallway: ~6 m of the route, then a repeat 0.4 m to the left.
    auto r = test::run_tnr("sim --world hallway --pass teach --seconds 8 --out " + (*dir_ / "teach").string());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    r = test::run_tnr("sim --world hallway --pass repeat --offset 0.4 --seconds 8 --out " + (*dir_ / "repeat").string());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    teach_ = new Pass(test::load_sim_pass(*dir_ / "teach", tnr::test::config_dir()));
    repeat_ = new Pass(test::load_sim_pass(*dir_ / "repeat", tnr::test::config_dir()));
    settings_ = new tools::TeachRepeatSettings(
        tools::load_teach_repeat_settings(std::filesystem::path(tnr::test::config_dir()) / "teach_repeat.yaml"));
  }
  static void TearDownTestSuite() {
    delete teach_;
    delete repeat_;
    delete settings_;
    delete dir_;
  }
  // Feeds the truth up to time t (plus a margin) into `track` as if it were the odometry.
  static void feed(const Pass& p, std::size_t& next, double t, loc::OdometryTrack& track) {
    test::feed_truth(p, next, t, track);
  }
  // Replays the repeat pass through a RepeatLocaliser on `map` (started here; false when it
  // would not start), handing each scan's step to `on_step`.
  template <class OnStep>
  static bool replay_repeat(MemoryMap& map, const loc::RepeatConfig& rc, OnStep on_step) {
    const auto& s = *settings_;
    loc::RepeatLocaliser rep(rc, s.icp.icp, s.local_map, s.elevation, base_from_sensor(), 140000, map,
                             loc::TaughtPath(map.path()));
    std::string error;
    if (!rep.start(error)) return false;
    loc::OdometryTrack track(s.odometry_buffer);
    std::size_t next = 0;
    for (const auto& scan : repeat_->scans) {
      feed(*repeat_, next, scan->info().end_time_s, track);
      on_step(rep.on_scan(*scan, track));
    }
    return true;
  }
  static MemoryMap teach_map(std::vector<loc::TeachStep>* steps = nullptr, std::uint64_t* allocations = nullptr) {
    const auto& s = *settings_;
    loc::TeachMapper teach(s.teach, s.icp.icp, s.local_map, s.elevation, base_from_sensor(), 140000);
    loc::OdometryTrack track(s.odometry_buffer);
    MemoryMap map;
    std::size_t next = 0;
    if (allocations) *allocations = 0;
    for (const auto& scan : teach_->scans) {
      feed(*teach_, next, scan->info().end_time_s, track);
      test::ThreadAllocationCounter counter;  // this thread's: the target builder's are its own
      const loc::TeachStep step = teach.on_scan(*scan, track);
      if (allocations) *allocations += counter.count();
      if (steps) steps->push_back(step);
      if (step.new_node) map.add(teach.last_node());
    }
    return map;
  }
  static test::TempDir* dir_;
  static Pass* teach_;
  static Pass* repeat_;
  static tools::TeachRepeatSettings* settings_;
};
test::TempDir* TeachRepeat::dir_ = nullptr;
Pass* TeachRepeat::teach_ = nullptr;
Pass* TeachRepeat::repeat_ = nullptr;
tools::TeachRepeatSettings* TeachRepeat::settings_ = nullptr;

TEST_F(TeachRepeat, TeachMakesNodesAtTheConfiguredSpacingWithoutAllocatingOnAnyScan) {
  std::vector<loc::TeachStep> steps;
  std::uint64_t allocations = 0;
  const MemoryMap map = teach_map(&steps, &allocations);
  ASSERT_GT(map.poses.size(), 10u);
  for (std::size_t i = 1; i < map.poses.size(); ++i) {
    const Eigen::Isometry3d rel = map.poses[i - 1].inverse() * map.poses[i];
    EXPECT_GE(rel.translation().norm() + 1e-9, settings_->teach.node_spacing_m) << i;
    EXPECT_LT(rel.translation().norm(), 0.2 + 0.12) << i;  // at 0.8 m/s a scan moves 8 cm
  }
  // No scan allocates on the perception thread, new nodes included (their targets are built on
  // the TargetBuilder's thread): the fixed-memory path.
  EXPECT_EQ(allocations, 0u) << "over " << steps.size() << " scans, " << map.poses.size() << " of them new nodes";
  std::size_t tracked = 0;
  for (const auto& s : steps) tracked += s.event == loc::TeachEvent::Tracked || s.event == loc::TeachEvent::NewNode;
  EXPECT_GT(tracked, steps.size() * 9 / 10);
  // The node chain's length against the true distance driven between the first and last
  // node: scan-to-node ICP with the odometry prior, the shipped config.
  auto truth_x = [&](double t) {
    for (const auto& s : teach_->truth)
      if (s.t >= t) return s.x;
    return teach_->truth.back().x;
  };
  double chain = 0;
  for (std::size_t i = 1; i < map.poses.size(); ++i)
    chain += (map.poses[i].translation() - map.poses[i - 1].translation()).norm();
  const double driven = truth_x(map.times.back()) - truth_x(map.times.front());
  EXPECT_NEAR(chain, driven, 0.10 * driven);
}

// Node switches included: the next node is loaded and its target built on the prefetcher's
// thread, so the perception thread never allocates, not even on a switch.
TEST_F(TeachRepeat, RepeatLocalisesAtTheOffsetSwitchesNodesAndDoesNotAllocatePerScan) {
  MemoryMap map = teach_map();
  std::vector<Eigen::Vector2d> path;
  for (const auto& p : map.poses) path.push_back(p.translation().head<2>());
  const auto& s = *settings_;
  loc::RepeatConfig rc = s.repeat;
  rc.wait_for_next_node = true;  // a replay: deterministic switches
  loc::RepeatLocaliser rep(rc, s.icp.icp, s.local_map, s.elevation, base_from_sensor(), 140000, map,
                           loc::TaughtPath(path));
  std::string error;
  ASSERT_TRUE(rep.start(error)) << error;
  loc::OdometryTrack track(s.odometry_buffer);
  std::size_t next = 0, localised = 0, switches = 0;
  std::uint64_t allocations = 0;
  double cross_sum = 0;
  for (const auto& scan : repeat_->scans) {
    feed(*repeat_, next, scan->info().end_time_s, track);
    test::ThreadAllocationCounter counter;
    const loc::RepeatStep step = rep.on_scan(*scan, track);
    allocations += counter.count();
    if (step.switched_node) ++switches;
    if (step.localised) {
      ++localised;
      cross_sum += step.track.cross_track;
    }
  }
  const std::size_t n = repeat_->scans.size();
  EXPECT_GE(localised, n - 2) << "of " << n;
  EXPECT_NEAR(cross_sum / static_cast<double>(localised), 0.4, 0.05);  // the driven offset
  EXPECT_GT(rep.counters().node_switches, map.poses.size() / 2);
  EXPECT_EQ(rep.counters().switches_deferred, 0u);  // waited for, as asked
  EXPECT_GT(switches, 5u);
  EXPECT_EQ(allocations, 0u) << "over " << n << " scans, " << switches << " of them switching nodes";
}

// Teach also makes a node for 5 deg of turn (pitching onto a ramp included), so a node can
// follow the last one by a few centimetres; the chord between the two then points anywhere.
// Here a twin of node 3 sits 3 cm to its right and 5 mm behind it (an ICP correction can step
// a pose back by millimetres), with the same heading and the same local map seen from there:
// the robot must still pass it and go on switching to the end of the route. (Judged by the
// chord, which points right and back, the twin lay "ahead" forever: the robot stayed on node 3.)
TEST_F(TeachRepeat, ANodeCentimetresAfterTheLastIsStillPassed) {
  MemoryMap map = teach_map();
  const std::size_t i = 3;
  ASSERT_GT(map.poses.size(), i + 5);
  Eigen::Isometry3d twin = map.poses[i];
  twin.translation() += map.poses[i].linear() * Eigen::Vector3d(-0.005, -0.03, 0.0);
  const Eigen::Isometry3f twin_from_node = (twin.inverse() * map.poses[i]).cast<float>();
  mapping::FeatureCloud cloud(map.clouds[i].capacity());
  for (std::size_t k = 0; k < map.clouds[i].size(); ++k)
    cloud.push(twin_from_node * map.clouds[i].points()[k], map.clouds[i].classes()[k], map.clouds[i].variances()[k]);
  map.poses.insert(map.poses.begin() + static_cast<std::ptrdiff_t>(i + 1), twin);
  map.clouds.insert(map.clouds.begin() + static_cast<std::ptrdiff_t>(i + 1), std::move(cloud));
  map.times.insert(map.times.begin() + static_cast<std::ptrdiff_t>(i + 1), map.times[i] + 0.05);

  loc::RepeatConfig rc = settings_->repeat;
  rc.wait_for_next_node = true;
  std::size_t localised = 0, last_node = 0;
  ASSERT_TRUE(replay_repeat(map, rc, [&](const loc::RepeatStep& step) {
    localised += step.localised;
    last_node = step.node_index;
  }));
  const std::size_t n = repeat_->scans.size();
  EXPECT_GE(localised, n - 2) << "of " << n;
  EXPECT_GT(last_node, i + 2);
  EXPECT_GE(last_node + 3, map.poses.size());  // switched all the way along the route
}

// The local maps from node i on, turned by `angle` about `axis` through each node's sensor: from
// there on, what ICP finds disagrees with the odometry prior by that rotation.
MemoryMap turned_from(MemoryMap map, std::size_t i, const Eigen::Vector3d& axis, double angle) {
  const Eigen::Matrix3f R = Eigen::AngleAxisd(angle, axis).toRotationMatrix().cast<float>();
  for (std::size_t j = i; j < map.clouds.size(); ++j) {
    mapping::FeatureCloud cloud(map.clouds[j].capacity());
    for (std::size_t k = 0; k < map.clouds[j].size(); ++k)
      cloud.push(R * map.clouds[j].points()[k], map.clouds[j].classes()[k], map.clouds[j].variances()[k]);
    map.clouds[j] = std::move(cloud);
  }
  return map;
}

// A robot that tips onto a ramp pitches by the slope within a scan or two, and wheel odometry
// says nothing of it: from the node where the map is pitched 12 deg against the prior, ICP is
// still accepted (the ground pins the tilt). The same 12 deg in heading, which odometry does
// measure, is refused, and lies outside the acquisition ellipsoid (10.3 deg): lost, not believed.
TEST_F(TeachRepeat, ASuddenTiltIsFollowedAndTheSameTurnInHeadingIsRefused) {
  const MemoryMap map = teach_map();
  const std::size_t i = 4;
  ASSERT_GT(map.poses.size(), i + 5);
  const double angle = 12.0 * std::numbers::pi / 180.0;
  loc::RepeatConfig rc = settings_->repeat;
  rc.wait_for_next_node = true;
  for (const bool tilt : {true, false}) {
    MemoryMap turned = turned_from(map, i, tilt ? Eigen::Vector3d::UnitY() : Eigen::Vector3d::UnitZ(), angle);
    std::size_t localised_after = 0, scans_after = 0, last_node = 0, jumps_refused = 0;
    double max_pitch = 0;
    ASSERT_TRUE(replay_repeat(turned, rc, [&](const loc::RepeatStep& step) {
      last_node = std::max(last_node, step.node_index);
      if (step.node_index < i || step.switched_node) return;  // ICP'd against node i - 1 or before
      ++scans_after;
      localised_after += step.localised;
      jumps_refused += step.reason == "jump from the prior too large";
      if (step.localised) max_pitch = std::max(max_pitch, std::abs(std::asin(step.T_node_sensor.linear()(2, 0))));
    }));
    if (tilt) {
      ASSERT_GT(scans_after, 10u);
      EXPECT_EQ(jumps_refused, 0u);
      EXPECT_GE(localised_after + 1, scans_after) << "of " << scans_after << " scans against the pitched nodes";
      EXPECT_NEAR(max_pitch, angle, 0.02);  // the pitch found, relative to the node
      EXPECT_GE(last_node + 3, map.poses.size());
    } else {
      EXPECT_GT(scans_after, 10u);
      EXPECT_EQ(localised_after, 0u) << "of " << scans_after;  // lost, never re-acquired
    }
  }
}

// Until its first accepted scan the robot is where the odometry took it from the taught start,
// not still "at the start". Here the lidar is blind (no points) for the first 2.5 s of the pass,
// while the robot drives 2 m down the corridor: a localiser that stayed at node 0 until a scan
// matched would register that first real scan against node 0 from the start's pose, and a
// corridor slides. Every accepted scan must lie where the robot truly is.
TEST_F(TeachRepeat, ARobotNotYetLocalisedDeadReckonsFromTheStart) {
  MemoryMap map = teach_map();
  const auto& s = *settings_;
  loc::RepeatConfig rc = s.repeat;
  rc.wait_for_next_node = true;
  loc::RepeatLocaliser rep(rc, s.icp.icp, s.local_map, s.elevation, base_from_sensor(), 140000, map,
                           loc::TaughtPath(map.path()));
  std::string error;
  ASSERT_TRUE(rep.start(error)) << error;
  const auto& truth = repeat_->truth;
  const auto travelled = [&](double t) {  // along the straight hallway, from the pass's start
    std::size_t i = 0;
    while (i + 1 < truth.size() && truth[i + 1].t <= t) ++i;
    return std::hypot(truth[i].x - truth.front().x, truth[i].y - truth.front().y);
  };
  loc::OdometryTrack track(s.odometry_buffer);
  fw::Scan blind(16);
  std::size_t next = 0, localised = 0, wrong = 0;
  double worst = 0;
  for (const auto& scan : repeat_->scans) {
    const double t = scan->info().end_time_s;
    feed(*repeat_, next, t, track);
    blind.clear();
    blind.info().start_time_s = scan->info().start_time_s;
    blind.info().end_time_s = t;
    const loc::RepeatStep step = rep.on_scan(t - truth.front().t < 2.5 ? blind : *scan, track);
    if (!step.localised) continue;
    ++localised;
    const double e = std::abs(step.track.along_track - travelled(t));
    worst = std::max(worst, e);
    wrong += e > 0.3;
  }
  EXPECT_GT(localised, repeat_->scans.size() / 3);
  EXPECT_EQ(wrong, 0u) << "worst along-track error " << worst << " m";
}

// Re-acquisition is judged from the last localised pose moved by the odometry, not from a scan
// accepted while re-acquiring (not yet believed). The map from node 4 on is turned 8 deg (inside
// the 10.3 deg acquisition ellipsoid, outside tracking's 5.7 deg), from node 12 on 16 deg, and
// re-acquisition never completes (reacquire_scans 1000): a scan re-acquired at 8 deg must not
// become the reference that lets one at 16 deg in (16 deg from where the odometry says).
TEST_F(TeachRepeat, PartialReacquisitionsDoNotWalkThePoseAway) {
  MemoryMap map = teach_map();
  ASSERT_GT(map.poses.size(), 20u);
  const double deg = std::numbers::pi / 180.0;
  map = turned_from(turned_from(map, 4, Eigen::Vector3d::UnitZ(), 8.0 * deg), 12, Eigen::Vector3d::UnitZ(), 8.0 * deg);
  loc::RepeatConfig rc = settings_->repeat;
  rc.wait_for_next_node = true;
  rc.reacquire_scans = 1000;
  std::size_t reacquired = 0, at_8 = 0;
  double worst_deg = 0;
  ASSERT_TRUE(replay_repeat(map, rc, [&](const loc::RepeatStep& step) {
    if (step.reason != "re-acquiring") return;
    ++reacquired;
    const double yaw = std::abs(std::atan2(step.icp.T_target_source.linear()(1, 0), step.icp.T_target_source.linear()(0, 0)));
    worst_deg = std::max(worst_deg, yaw / deg);
    at_8 += std::abs(yaw / deg - 8.0) < 1.0;
  }));
  EXPECT_GT(at_8, 0u) << "of " << reacquired;  // the 8 deg nodes are re-acquired ...
  EXPECT_LT(worst_deg, rc.acquire_theta_rad / deg);  // ... the 16 deg ones never
}

TEST_F(TeachRepeat, AStartOutsideTheAcquisitionEllipsoidIsLostNotBelieved) {
  MemoryMap map = teach_map();
  loc::RepeatConfig rc = settings_->repeat;
  rc.acquire_y_m = 0.2;  // the repeat pass starts 0.4 m to the left: outside a 0.2 m ellipsoid
  std::size_t localised = 0, lost = 0;
  ASSERT_TRUE(replay_repeat(map, rc, [&](const loc::RepeatStep& step) {
    localised += step.localised;
    lost += step.state == loc::RepeatState::Lost;
  }));
  EXPECT_EQ(localised, 0u);
  EXPECT_EQ(lost, repeat_->scans.size());
}

}  // namespace
