// The HDL-32E simulator against analytic surfaces, read back through the real driver
// (ScanAssembler with default settings): packet rate and layout, firing times and azimuths,
// ranges on the surfaces, motion distortion and its removal, dual return, dropouts, position
// packets and determinism.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "hdl32e_position_sim.hpp"
#include "hdl32e_sim.hpp"
#include "sim_lidar_scene.hpp"
#include "tnr/drivers/scan_assembler.hpp"
#include "tnr/firmware_iface/hdl32e_lasers.hpp"
#include "tnr/firmware_iface/hdl32e_position_packet.hpp"
#include "tnr/firmware_iface/nmea.hpp"

namespace {

using namespace tnr;
using sim::testing::AnalyticCylinder;
using sim::testing::AnalyticPlane;
using sim::testing::AnalyticScene;
using sim::testing::LinearTrajectory;
namespace hdl = fw::hdl32e;

// 2023-11-14 22:13:20.123456 UTC: epoch seconds with a fraction, well inside an hour.
constexpr double kT0 = 1'700'000'000.123456;
constexpr double kHeight = 1.0;  // lidar above the ground plane z = 0

struct Scans final : drivers::ScanSink {
  struct One {
    fw::ScanInfo info;
    std::vector<fw::ScanPoint> points;
  };
  std::vector<One> scans;
  void on_scan(fw::Scan& s) override {
    One o{s.info(), {}};
    o.points.reserve(s.size());
    for (std::size_t i = 0; i < s.size(); ++i) o.points.push_back(s.point(i));
    scans.push_back(std::move(o));
  }
  std::vector<const One*> complete() const {
    std::vector<const One*> c;
    for (const auto& s : scans)
      if (s.info.complete()) c.push_back(&s);
    return c;
  }
};

struct Capture {
  std::vector<drivers::LidarPacket> packets;
  std::uint64_t data = 0, position = 0;
};

Capture simulate(const sim::LidarSimConfig& c, const sim::RayCaster& caster, const sim::SensorTrajectory& traj) {
  Capture cap;
  sim::Hdl32eSim s(c, caster);
  s.run(traj, [&](const drivers::LidarPacket& p) { cap.packets.push_back(p); });
  cap.data = s.data_packets();
  cap.position = s.position_packets();
  return cap;
}

// Decodes the data packets with the driver's defaults.
drivers::ScanAssembler decode(const Capture& cap, Scans& out) {
  drivers::ScanAssembler a(drivers::DecoderSettings{}, drivers::AssemblerSettings{});
  for (const auto& p : cap.packets)
    if (p.kind == drivers::LidarPacketKind::Data) {
      EXPECT_EQ(a.push(p.payload(), p.stamp_s, out), drivers::DecodeStatus::Ok);
    }
  a.flush(out);
  return a;
}

AnalyticScene ground_and_cylinder() {
  AnalyticScene s;
  s.planes.push_back({Eigen::Vector3d::UnitZ(), 0.0, 0.3});
  s.cylinders.push_back({6.0, 3.0, 1.5, 0.8});
  return s;
}

sim::RayCaster caster_of(const AnalyticScene& s) {
  return [&s](const sim::Ray& r, double t, double lo, double hi, sim::Hit& h) { return s.cast(r, t, lo, hi, h); };
}

TEST(SimLidar, PacketRateLayoutAndOrder) {
  const AnalyticScene scene = ground_and_cylinder();
  sim::LidarSimConfig c;
  const double seconds = 1.0;
  const LinearTrajectory traj(kT0, kT0 + seconds, {0, 0, kHeight}, Eigen::Vector3d::Zero());
  const Capture cap = simulate(c, caster_of(scene), traj);

  // Packets whose last firing (542.592 us after the first) falls inside the second.
  const auto expected = static_cast<std::uint64_t>(std::floor((seconds - 542.592e-6) / 552.96e-6)) + 1;
  EXPECT_EQ(cap.data, expected);
  EXPECT_NEAR(static_cast<double>(cap.data) / seconds, 1808.4, 1.0);
  EXPECT_NEAR(static_cast<double>(cap.position), 198.0 * seconds, 1.0);

  double last = -1;
  std::uint64_t data = 0;
  for (const auto& p : cap.packets) {
    EXPECT_GE(p.stamp_s, last);  // record-time order
    last = p.stamp_s;
    EXPECT_EQ(p.source_ip, 0xC0A801C9u);
    EXPECT_EQ(p.dest_ip, 0xFFFFFFFFu);
    if (p.kind == drivers::LidarPacketKind::Data) {
      ASSERT_EQ(p.size, hdl::kDataPacketSize);
      EXPECT_EQ(p.source_port, 2368);
      EXPECT_EQ(p.dest_port, 2368);
      hdl::DataPacket d;
      ASSERT_EQ(hdl::parse_data_packet(p.payload(), d), hdl::DataPacketStatus::Ok);
      EXPECT_EQ(d.return_mode, 0x37);
      EXPECT_EQ(d.product_id, 0x21);
      // Stamp = the last firing + latency; sensor time = the last firing, us past the hour.
      const double last_firing = kT0 + static_cast<double>(data) * 552.96e-6 + 542.592e-6;
      EXPECT_NEAR(p.stamp_s, last_firing + c.record_latency_s, 1e-6);
      const double in_hour = std::fmod(last_firing, 3600.0) * 1e6;
      EXPECT_NEAR(static_cast<double>(d.timestamp_us), in_hour, 0.5 + 0.3);  // whole us, epoch double
      for (const auto& b : d.blocks) EXPECT_LT(b.azimuth, 36000);
      ++data;
    } else {
      ASSERT_EQ(p.size, hdl::kPositionPacketSize);
      EXPECT_EQ(p.source_port, 8308);
      EXPECT_EQ(p.dest_port, 8308);
    }
  }
}

TEST(SimLidar, ScansPerSecondAndFiringsPerRevolution) {
  const AnalyticScene scene = ground_and_cylinder();
  sim::LidarSimConfig c;
  c.dropout_probability = 0;  // every laser-0 firing hits the ground: one point per firing
  const LinearTrajectory traj(kT0, kT0 + 1.05, {0, 0, kHeight}, Eigen::Vector3d::Zero());
  Scans scans;
  const auto a = decode(simulate(c, caster_of(scene), traj), scans);
  EXPECT_EQ(a.counters().gaps, 0u);
  EXPECT_EQ(a.counters().lost_packets, 0u);
  const auto complete = scans.complete();
  ASSERT_GE(complete.size(), 9u);
  EXPECT_LE(complete.size(), 11u);
  for (const auto* s : complete) {
    // 60 / 600 rpm / 46.08 us = 2170.1 firing sequences a revolution.
    const auto lowest = std::count_if(s->points.begin(), s->points.end(), [](const fw::ScanPoint& p) { return p.laser == 0; });
    EXPECT_GE(lowest, 2170);
    EXPECT_LE(lowest, 2171);
    EXPECT_NEAR(s->info.end_time_s - s->info.start_time_s, 0.1, 0.0001);
    EXPECT_EQ(s->info.return_mode, 0x37);
  }
}

// Every cast is recorded, so each decoded point can be matched with the firing it came from.
struct RecordingCaster {
  const AnalyticScene* scene;
  std::vector<double>* times;
  std::vector<Eigen::Vector3d>* dirs;
  bool operator()(const sim::Ray& r, double t, double lo, double hi, sim::Hit& h) const {
    times->push_back(t);
    dirs->push_back(r.direction);
    return scene->cast(r, t, lo, hi, h);
  }
};

TEST(SimLidar, PointTimesAndAzimuthsFollowTheFiringModel) {
  const AnalyticScene scene = ground_and_cylinder();
  sim::LidarSimConfig c;
  c.start_azimuth_deg = 123.45;
  std::vector<double> times;
  std::vector<Eigen::Vector3d> dirs;
  const LinearTrajectory traj(kT0, kT0 + 0.25, {0, 0, kHeight}, Eigen::Vector3d::Zero());
  Scans scans;
  decode(simulate(c, RecordingCaster{&scene, &times, &dirs}, traj), scans);
  ASSERT_GE(scans.scans.size(), 2u);
  const double rate_deg_s = 600.0 / 60.0 * 360.0;
  std::size_t checked = 0;
  double worst_dt = 0, sum_dt = 0, signed_dt = 0, worst_az = 0, worst_dir = 0;
  for (const auto& s : scans.scans)
    for (const auto& p : s.points) {
      const double t = p.time_s - c.record_latency_s;  // the decoder cannot know the latency
      const double from_seq = (t - kT0 - p.laser * 1.152e-6) / 46.08e-6;
      const auto seq = static_cast<std::size_t>(std::llround(from_seq));
      const std::size_t index = seq * 32 + p.laser;
      ASSERT_LT(index, times.size());
      worst_dt = std::max(worst_dt, std::abs(t - times[index]));
      sum_dt += std::abs(t - times[index]);
      signed_dt += t - times[index];
      double az_err = std::fmod(c.start_azimuth_deg + rate_deg_s * (times[index] - kT0) - p.azimuth_deg, 360.0);
      az_err = std::abs(std::remainder(az_err, 360.0));
      worst_az = std::max(worst_az, az_err);
      const Eigen::Vector3d d = Eigen::Vector3d(p.x, p.y, p.z).normalized();
      worst_dir = std::max(worst_dir, std::acos(std::min(1.0, d.dot(dirs[index]))) * 180.0 / std::numbers::pi);
      ++checked;
    }
  EXPECT_GT(checked, 10000u);
  // The sensor stamps whole microseconds (each within 0.5 us of its last firing) and the driver
  // anchors its clock on the smallest record - sensor offset seen, so a point's time is within
  // 1 us of its firing, plus the 0.24 us resolution of a double holding epoch seconds (twice).
  EXPECT_LT(worst_dt, 1.5e-6);
  EXPECT_LT(sum_dt / static_cast<double>(checked), 1.0e-6) << "signed mean " << signed_dt / static_cast<double>(checked);
  // The block azimuth is sent in 0.01 deg and the decoder interpolates between rounded steps.
  EXPECT_LT(worst_az, 0.02);
  EXPECT_LT(worst_dir, 0.02);
}

TEST(SimLidar, PointsLieOnTheSurfaces) {
  const AnalyticScene scene = ground_and_cylinder();
  sim::LidarSimConfig c;
  const LinearTrajectory traj(kT0, kT0 + 0.3, {0, 0, kHeight}, Eigen::Vector3d::Zero());
  Scans scans;
  decode(simulate(c, caster_of(scene), traj), scans);
  double ss_plane = 0, ss_cyl = 0, worst = 0;
  std::size_t n_plane = 0, n_cyl = 0;
  const Eigen::Vector3d origin(0, 0, kHeight);
  for (const auto& s : scans.scans)
    for (const auto& p : s.points) {
      const Eigen::Vector3d local(p.x, p.y, p.z);
      sim::Hit h;
      ASSERT_TRUE(scene.cast({origin, local.normalized()}, 0, 0.3, 100, h));
      const double along = p.distance - h.range;  // the noise, along the ray
      worst = std::max(worst, std::abs(along));
      const Eigen::Vector3d w = origin + local;
      if (h.surface == 0) {
        ss_plane += along * along;
        ++n_plane;
        EXPECT_NEAR(w.z(), 0.0, 5 * c.range_noise_sd_m);
      } else {
        const double radial = std::hypot(w.x() - 6.0, w.y() - 3.0) - 1.5;
        ss_cyl += radial * radial;
        ++n_cyl;
        EXPECT_NEAR(radial, 0.0, 5 * c.range_noise_sd_m);
      }
    }
  ASSERT_GT(n_plane, 10000u);
  ASSERT_GT(n_cyl, 1000u);
  // Range noise sd 2 cm, plus the 2 mm quantum (0.6 mm sd).
  EXPECT_NEAR(std::sqrt(ss_plane / static_cast<double>(n_plane)), 0.02, 0.002);
  EXPECT_LT(std::sqrt(ss_cyl / static_cast<double>(n_cyl)), 0.022);  // radial <= along the ray
  EXPECT_LT(worst, 6 * c.range_noise_sd_m);
}

TEST(SimLidar, MotionDistortsAScanAndTheTrajectoryUndoesIt) {
  AnalyticScene scene;
  scene.planes.push_back({Eigen::Vector3d::UnitZ(), 0.0, 0.3});
  scene.planes.push_back({Eigen::Vector3d::UnitX(), 10.0, 0.6});  // a wall ahead, across the path
  sim::LidarSimConfig c;
  c.range_noise_sd_m = 0.005;  // small, so the 10 cm of motion stands out
  c.record_latency_s = 0;      // point times are then the firing times
  const LinearTrajectory traj(kT0, kT0 + 0.35, {0, 0, kHeight}, {1.0, 0, 0});
  Scans scans;
  decode(simulate(c, caster_of(scene), traj), scans);
  const auto complete = scans.complete();
  ASSERT_GE(complete.size(), 2u);
  const auto& s = *complete[1];

  // Wall points (not ground) of one revolution, in the lidar frame as decoded.
  std::vector<double> raw_x, deskewed_res;
  for (const auto& p : s.points) {
    if (p.z < -0.8 || std::abs(p.y) > 3.0 || p.x < 8.0) continue;
    raw_x.push_back(p.x);
    const Eigen::Vector3d w = traj.lidar_pose(p.time_s) * Eigen::Vector3d(p.x, p.y, p.z);
    deskewed_res.push_back(w.x() - 10.0);
  }
  ASSERT_GT(raw_x.size(), 500u);
  std::sort(raw_x.begin(), raw_x.end());
  const double spread = raw_x[raw_x.size() * 995 / 1000] - raw_x[raw_x.size() * 5 / 1000];
  EXPECT_NEAR(spread, 0.1, 0.025);  // 1 m/s over the 0.1 s revolution

  double ss = 0, worst = 0;
  for (double r : deskewed_res) {
    ss += r * r;
    worst = std::max(worst, std::abs(r));
  }
  const double rms = std::sqrt(ss / static_cast<double>(deskewed_res.size()));
  EXPECT_LT(rms, 1.2 * c.range_noise_sd_m);
  std::sort(deskewed_res.begin(), deskewed_res.end(), [](double a, double b) { return std::abs(a) < std::abs(b); });
  EXPECT_LT(std::abs(deskewed_res[deskewed_res.size() * 99 / 100]), 3 * c.range_noise_sd_m);
}

TEST(SimLidar, DualReturnWithOneSurfaceGivesBothPoints) {
  const AnalyticScene scene = ground_and_cylinder();
  sim::LidarSimConfig c;
  c.dual_return = true;
  const double seconds = 0.25;
  const LinearTrajectory traj(kT0, kT0 + seconds, {0, 0, kHeight}, Eigen::Vector3d::Zero());
  const Capture cap = simulate(c, caster_of(scene), traj);
  EXPECT_NEAR(static_cast<double>(cap.data) / seconds, 3616.8, 4.0);
  for (const auto& p : cap.packets) {
    if (p.kind != drivers::LidarPacketKind::Data) continue;
    hdl::DataPacket d;
    ASSERT_EQ(hdl::parse_data_packet(p.payload(), d), hdl::DataPacketStatus::Ok);
    EXPECT_EQ(d.return_mode, 0x39);
    for (int b = 0; b < 12; b += 2) {
      EXPECT_EQ(d.blocks[b].azimuth, d.blocks[b + 1].azimuth);
      EXPECT_EQ(d.blocks[b].distance, d.blocks[b + 1].distance);
    }
  }
  Scans scans;
  decode(cap, scans);
  const auto complete = scans.complete();
  ASSERT_GE(complete.size(), 1u);
  for (const auto* s : complete) {
    EXPECT_EQ(s->info.return_mode, 0x39);
    const auto lowest = std::count_if(s->points.begin(), s->points.end(), [](const fw::ScanPoint& p) { return p.laser == 0; });
    EXPECT_NEAR(static_cast<double>(lowest), 2170, 15);  // dropouts remove a few
    for (const auto& p : s->points) EXPECT_EQ(p.ret, fw::ReturnKind::Both);
  }
}

TEST(SimLidar, DropoutRate) {
  AnalyticScene room;  // inside a cylinder: every ray hits something
  room.cylinders.push_back({0, 0, 20.0, 0.5});
  sim::LidarSimConfig c;
  c.dropout_probability = 0.05;
  const LinearTrajectory traj(kT0, kT0 + 0.5, {0, 0, kHeight}, Eigen::Vector3d::Zero());
  const Capture cap = simulate(c, caster_of(room), traj);
  Scans scans;
  const auto a = decode(cap, scans);
  const double firings = static_cast<double>(cap.data) * 384.0;
  const double rate = static_cast<double>(a.decoder_counters().zero_returns) / firings;
  EXPECT_NEAR(rate, 0.05, 0.003);  // ~350k firings: sd of the rate 0.0004
  EXPECT_EQ(a.decoder_counters().out_of_range, 0u);
}

TEST(SimLidar, NoReturnBeyondMaxRange) {
  AnalyticScene scene;
  scene.cylinders.push_back({0, 0, 50.0, 0.5});
  sim::LidarSimConfig c;
  c.max_range_m = 40.0;
  const LinearTrajectory traj(kT0, kT0 + 0.05, {0, 0, kHeight}, Eigen::Vector3d::Zero());
  const Capture cap = simulate(c, caster_of(scene), traj);
  for (const auto& p : cap.packets) {
    if (p.kind != drivers::LidarPacketKind::Data) continue;
    hdl::DataPacket d;
    ASSERT_EQ(hdl::parse_data_packet(p.payload(), d), hdl::DataPacketStatus::Ok);
    for (const auto& b : d.blocks)
      for (auto r : b.distance) EXPECT_EQ(r, 0);
  }
}

TEST(SimLidar, IntensityFollowsReflectivityAndIncidence) {
  AnalyticScene scene;
  scene.planes.push_back({Eigen::Vector3d::UnitZ(), 0.0, 1.0});
  sim::LidarSimConfig c;
  c.range_noise_sd_m = 0;
  const LinearTrajectory traj(kT0, kT0 + 0.02, {0, 0, kHeight}, Eigen::Vector3d::Zero());
  Scans scans;
  decode(simulate(c, caster_of(scene), traj), scans);
  ASSERT_FALSE(scans.scans.empty());
  for (const auto& p : scans.scans[0].points) {
    // A ground hit's incidence cosine is the sine of the beam's depression.
    const double cos_inc = std::abs(std::sin(hdl::kNominalVerticalDeg[p.laser] * std::numbers::pi / 180.0));
    const double x = p.distance / 100.0;
    EXPECT_NEAR(p.intensity, 255.0 * cos_inc / (1 + x * x), 1.0);
  }
}

TEST(SimLidar, PositionPacketsParse) {
  const AnalyticScene scene = ground_and_cylinder();
  sim::LidarSimConfig c;
  const LinearTrajectory traj(kT0, kT0 + 1.5, {0, 0, kHeight}, {1.0, 0.0, 0});  // 1 m/s east
  const Capture cap = simulate(c, caster_of(scene), traj);
  std::size_t n = 0;
  for (const auto& p : cap.packets) {
    if (p.kind != drivers::LidarPacketKind::Position) continue;
    hdl::PositionPacket pos;
    ASSERT_EQ(hdl::parse_position_packet(p.payload(), pos), hdl::PositionPacketStatus::Ok);
    fw::nmea::Gprmc g;
    ASSERT_EQ(fw::nmea::parse_gprmc(pos.sentence(), g), fw::nmea::Status::Ok) << pos.sentence();
    EXPECT_TRUE(g.valid_fix);
    EXPECT_EQ(g.year, 2023);
    EXPECT_EQ(g.month, 11);
    EXPECT_EQ(g.day, 14);
    EXPECT_EQ(g.hour, 22);
    EXPECT_NEAR(g.latitude_deg, 43.4643, 1e-4);
    EXPECT_NEAR(g.longitude_deg, -80.5204, 1e-4);
    // The fix is that of the last whole second; the sensor stamp is the packet's own time.
    const double t = p.stamp_s - c.record_latency_s;
    EXPECT_NEAR(g.seconds_of_hour(), std::fmod(std::floor(t), 3600.0), 1e-9);
    EXPECT_NEAR(pos.timestamp_us, std::fmod(t, 3600.0) * 1e6, 1.0);
    EXPECT_NEAR(g.speed_m_s, 1.0, 0.06);  // 0.1 knot resolution
    EXPECT_NEAR(g.course_deg, 90.0, 0.1);
    // At rest in rotation and at constant velocity: gravity on the z accelerometers only (units
    // 0 and 1's x, as on a real sensor), and so in the specific force.
    EXPECT_NEAR(hdl::to_si(pos.imu[0]).accel_x_m_s2, 9.80665, 0.02);
    EXPECT_NEAR(hdl::to_si(pos.imu[1]).accel_x_m_s2, 9.80665, 0.02);
    EXPECT_NEAR(hdl::to_si(pos.imu[0]).accel_y_m_s2, 0.0, 0.02);
    const hdl::ImuVector f = hdl::specific_force(pos);
    EXPECT_NEAR(f.x, 0.0, 0.02);
    EXPECT_NEAR(f.y, 0.0, 0.02);
    EXPECT_NEAR(f.z, 9.80665, 0.02);
    for (const auto& u : pos.imu) EXPECT_EQ(u.gyro, 0);
    EXPECT_NEAR(hdl::to_si(pos.imu[0]).temperature_c, 40.0, 0.2);
    ++n;
  }
  EXPECT_NEAR(static_cast<double>(n), 1.5 * 198, 1.0);
}

TEST(SimLidar, UtcCalendar) {
  const sim::UtcTime u = sim::utc_from_epoch(951'782'400);  // 2000-02-29 00:00:00
  EXPECT_EQ(u.year, 2000);
  EXPECT_EQ(u.month, 2);
  EXPECT_EQ(u.day, 29);
  const sim::UtcTime v = sim::utc_from_epoch(1'700'000'000);
  EXPECT_EQ(v.hour, 22);
  EXPECT_EQ(v.minute, 13);
  EXPECT_EQ(v.second, 20);
}

TEST(SimLidar, AcrossTheTopOfTheHour) {
  const AnalyticScene scene = ground_and_cylinder();
  sim::LidarSimConfig c;
  const double top = 1'699'999'200.0;  // 22:00:00 UTC
  const LinearTrajectory traj(top - 0.15, top + 0.15, {0, 0, kHeight}, Eigen::Vector3d::Zero());
  Scans scans;
  const auto a = decode(simulate(c, caster_of(scene), traj), scans);
  EXPECT_EQ(a.counters().gaps, 0u);
  EXPECT_EQ(a.counters().clock_jumps, 0u);
  EXPECT_GE(scans.complete().size(), 1u);
}

TEST(SimLidar, Deterministic) {
  const AnalyticScene scene = ground_and_cylinder();
  sim::LidarSimConfig c;
  const LinearTrajectory traj(kT0, kT0 + 0.2, {0, 0, kHeight}, {0.5, 0.2, 0});
  const Capture a = simulate(c, caster_of(scene), traj), b = simulate(c, caster_of(scene), traj);
  ASSERT_EQ(a.packets.size(), b.packets.size());
  for (std::size_t i = 0; i < a.packets.size(); ++i) {
    EXPECT_EQ(a.packets[i].stamp_s, b.packets[i].stamp_s);
    EXPECT_EQ(a.packets[i].bytes, b.packets[i].bytes);
  }
  c.seed = 2;
  const Capture d = simulate(c, caster_of(scene), traj);
  bool differs = false;
  for (std::size_t i = 0; i < a.packets.size() && !differs; ++i) differs = a.packets[i].bytes != d.packets[i].bytes;
  EXPECT_TRUE(differs);
}

}  // namespace
