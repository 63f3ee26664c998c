// The real HDL-32E capture from VeloView's test data must decode as VeloView's own test
// expects (Testing/monterey.test: 19 frames, per-frame point counts, four point values).
#include <gtest/gtest.h>

#include <cmath>

#include "test_support.hpp"
#include "tnr/drivers/hdl32e_driver.hpp"
#include "tnr/lidar_settings.hpp"

using namespace std::chrono_literals;
using tnr::drivers::AzimuthInterpolation;

namespace {

struct Frame {
  tnr::fw::ScanInfo info;
  std::vector<tnr::fw::ScanPoint> points;
};

class KeepAll final : public tnr::drivers::ScanSink {
 public:
  void on_scan(tnr::fw::Scan& scan) override {
    Frame f{scan.info(), {}};
    f.points.reserve(scan.size());
    for (std::size_t i = 0; i < scan.size(); ++i) f.points.push_back(scan.point(i));
    frames.push_back(std::move(f));
  }
  std::vector<Frame> frames;
};

std::vector<Frame> decode_monterey(AzimuthInterpolation interp, tnr::drivers::AssemblerCounters* counters = nullptr) {
  auto settings = tnr::tools::load_lidar_settings(std::filesystem::path(tnr::test::config_dir()) / "hdl32e.yaml", tnr::test::config_dir());
  settings.decoder.min_range_m = 0;  // VeloView keeps every non-zero return
  settings.decoder.azimuth_interpolation = interp;
  auto opened = tnr::drivers::open_lidar_source("pcap://" + tnr::test::monterey_pcap().string(), settings.source);
  EXPECT_TRUE(opened.source) << opened.error;
  tnr::drivers::Hdl32eDriver driver(*opened.source, settings.decoder, settings.assembler);
  KeepAll sink;
  while (driver.poll(sink, 100ms) == tnr::drivers::DriverStep::Scans) {
  }
  if (counters) *counters = driver.assembler().counters();
  return std::move(sink.frames);
}

struct VeloViewPoint {
  std::size_t index;
  double x, y, z;
  int intensity;
};
// monterey.test, frame 8, in VeloView's axes: x = r cos w sin a, y = r cos w cos a.
constexpr VeloViewPoint kFrame8[] = {{1, 0.0218793, 7.83493, -1.28724, 1},
                                     {4000, 4.3613, 8.19206, -1.97267, 28},
                                     {16000, 77.564000, -26.85900, 3.82785, 63},
                                     {49733, 0.00501329, 5.74481, -1.79261, 1}};

}  // namespace

TEST(Monterey, FrameCountsMatchVeloView) {
  tnr::drivers::AssemblerCounters c;
  const auto frames = decode_monterey(AzimuthInterpolation::Exact, &c);
  ASSERT_EQ(frames.size(), 19u);  // frame_count 19
  EXPECT_EQ(frames[0].points.size(), 27649u);
  EXPECT_EQ(frames[2].points.size(), 49485u);
  EXPECT_EQ(frames[8].points.size(), 49737u);
  EXPECT_EQ(frames[11].points.size(), 49778u);
  EXPECT_EQ(frames[18].points.size(), 396u);
  // All 19, as an independent decoder counted them (the capture's PROVENANCE.md).
  const std::size_t all[19] = {27649, 49426, 49485, 49543, 49523, 49615, 49667, 49673, 49737, 49758,
                               49788, 49778, 49713, 49847, 49866, 49868, 49771, 49697, 396};
  for (std::size_t k = 0; k < 19; ++k) EXPECT_EQ(frames[k].points.size(), all[k]) << "frame " << k;
  EXPECT_EQ(c.complete_scans, 17u);
  EXPECT_EQ(c.gaps, 0u);
  EXPECT_EQ(c.dropped(), 0u);
  EXPECT_FALSE(frames.front().info.complete());
  EXPECT_FALSE(frames.back().info.complete());
  for (std::size_t k = 1; k + 1 < frames.size(); ++k) {
    EXPECT_TRUE(frames[k].info.complete()) << k;
    // 11.8 Hz: one revolution takes 84.6-85.2 ms.
    EXPECT_NEAR(frames[k].info.end_time_s - frames[k].info.start_time_s, 0.0849, 0.0006) << k;
    EXPECT_LT(frames[k - 1].info.end_time_s, frames[k].info.start_time_s);
  }
}

TEST(Monterey, PointValuesMatchVeloViewWithItsRoundedInterpolation) {
  const auto frames = decode_monterey(AzimuthInterpolation::Rounded);
  ASSERT_EQ(frames.size(), 19u);
  const auto& f8 = frames[8].points;
  for (const VeloViewPoint& v : kFrame8) {
    const auto& p = f8.at(v.index);
    // VeloView x = -y (ours), y = x (ours); VeloView's own test tolerance is 1e-4.
    EXPECT_NEAR(-p.y, v.x, 1e-4) << "point " << v.index;
    EXPECT_NEAR(p.x, v.y, 1e-4) << "point " << v.index;
    EXPECT_NEAR(p.z, v.z, 1e-4) << "point " << v.index;
    EXPECT_EQ(p.intensity, v.intensity) << "point " << v.index;
  }
}

TEST(Monterey, ExactInterpolationDiffersFromVeloViewOnlyByItsRounding) {
  const auto frames = decode_monterey(AzimuthInterpolation::Exact);
  ASSERT_EQ(frames.size(), 19u);
  for (const VeloViewPoint& v : kFrame8) {
    const auto& p = frames[8].points.at(v.index);
    // VeloView rounds the advance to 0.01 deg: at most 0.005 deg of arc at this range.
    const double bound = p.distance * (0.005 * M_PI / 180.0) + 1e-4;
    EXPECT_NEAR(-p.y, v.x, bound) << "point " << v.index;
    EXPECT_NEAR(p.x, v.y, bound) << "point " << v.index;
    EXPECT_NEAR(p.z, v.z, 1e-4) << "point " << v.index;
  }
}

TEST(Monterey, PointsCarryFiringOrderRingsAndRecordTimes) {
  const auto frames = decode_monterey(AzimuthInterpolation::Exact);
  ASSERT_EQ(frames.size(), 19u);
  const auto& pts = frames[8].points;
  double previous = 0;
  for (const auto& p : pts) {
    ASSERT_GE(p.time_s, previous);
    previous = p.time_s;
    ASSERT_LT(p.laser, 32);
    ASSERT_EQ(p.ring, p.laser % 2 == 0 ? p.laser / 2 : 16 + (p.laser - 1) / 2);
    ASSERT_GE(p.azimuth_deg, 0.0f);
    ASSERT_LT(p.azimuth_deg, 360.0f);
    ASSERT_NEAR(std::sqrt(p.x * p.x + p.y * p.y + p.z * p.z), p.distance, 1e-3);
    ASSERT_EQ(p.ret, tnr::fw::ReturnKind::Strongest);
  }
  // The capture's record clock: 2012-12-11 22:06:34 UTC.
  EXPECT_NEAR(pts.front().time_s, 1355263594.7, 0.5);
}
