// Husky base: frames/s through decode (Lynx / Puma) + odometry in the base driver, one core.
// The frames are what four controllers send while the base drives an arc: per 20 ms, each
// node's velocity and travel feedback (Lynx) or speed and position replies (Puma).
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "tnr/drivers/base_driver.hpp"
#include "tnr/firmware_iface/lynx.hpp"
#include "tnr/firmware_iface/puma.hpp"

namespace {

using tnr::drivers::BaseDriver;
using tnr::drivers::BaseDriverConfig;
using tnr::fw::can::Frame;

struct Log {
  std::vector<Frame> frames;
  std::vector<double> stamps;
};

Log make_log(const BaseDriverConfig& c, int periods) {
  Log log;
  std::array<double, 4> travel{};
  for (int k = 0; k < periods; ++k) {
    const double t = k * 0.02;
    for (std::size_t i = 0; i < 4; ++i) {
      const double speed = i < 2 ? 4.0 : 5.0;  // rad/s: an arc to the left
      travel[i] += speed * 0.02;
      const double dir = c.directions[i];
      if (c.protocol == tnr::fw::BaseProtocol::Lynx) {
        log.frames.push_back(tnr::fw::lynx::encode_feedback(c.nodes[i], tnr::fw::lynx::FeedbackIndex::Velocity,
                                                            static_cast<float>(speed * dir)));
        log.frames.push_back(tnr::fw::lynx::encode_feedback(c.nodes[i], tnr::fw::lynx::FeedbackIndex::Travel,
                                                            static_cast<float>(travel[i] * dir)));
      } else {
        namespace p = tnr::fw::puma;
        log.frames.push_back(p::encode_16_16(p::Id::StatusSpeed, c.nodes[i],
                                             p::wheel_rad_s_to_motor_rpm(speed * dir, c.gear_ratio)));
        log.frames.push_back(p::encode_16_16(p::Id::StatusPosition, c.nodes[i],
                                             travel[i] * dir * c.gear_ratio / (2 * M_PI)));
      }
      log.stamps.push_back(t);
      log.stamps.push_back(t);
    }
  }
  return log;
}

void run(benchmark::State& state, tnr::fw::BaseProtocol protocol) {
  BaseDriverConfig c;
  c.protocol = protocol;
  if (protocol == tnr::fw::BaseProtocol::Puma) c.nodes = {2, 3, 4, 5};
  const Log log = make_log(c, 3000);  // 60 s of driving
  BaseDriver d(c);
  for (auto _ : state) {
    for (std::size_t i = 0; i < log.frames.size(); ++i) d.on_frame(log.frames[i], log.stamps[i]);
    benchmark::DoNotOptimize(d.odometry().pose().x);
  }
  state.counters["frames/s"] =
      benchmark::Counter(static_cast<double>(log.frames.size() * state.iterations()), benchmark::Counter::kIsRate);
  state.counters["updates"] = static_cast<double>(d.odometry().updates());
}

void BM_LynxDecodeOdometry(benchmark::State& s) { run(s, tnr::fw::BaseProtocol::Lynx); }
void BM_PumaDecodeOdometry(benchmark::State& s) { run(s, tnr::fw::BaseProtocol::Puma); }

}  // namespace

BENCHMARK(BM_LynxDecodeOdometry)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PumaDecodeOdometry)->Unit(benchmark::kMicrosecond);
BENCHMARK_MAIN();
