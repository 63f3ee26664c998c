// The HDL-32E simulator's speed: simulated sensor seconds per wall second (the real-time factor,
// goal > 5 on one core for the whole route simulation). The world here is analytic (a ground
// plane, two walls and eight trunks) to measure the sensor model itself (firing schedule, pose
// interpolation, noise, encoding), and each procedural world of config/worlds, driving its route
// at 1 m/s, where the World's ray casts take most of the time.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <string>

#include "../unit/sim_lidar_scene.hpp"
#include "hdl32e_sim.hpp"
#include "world.hpp"

namespace {

using namespace tnr;

sim::testing::AnalyticScene scene() {
  sim::testing::AnalyticScene s;
  s.planes.push_back({Eigen::Vector3d::UnitZ(), 0.0, 0.3});
  s.planes.push_back({Eigen::Vector3d::UnitY(), 4.0, 0.6});
  s.planes.push_back({-Eigen::Vector3d::UnitY(), 4.0, 0.6});
  for (int i = 0; i < 8; ++i) s.cylinders.push_back({-20.0 + 6.0 * i, (i % 2 ? 2.5 : -2.5), 0.3, 0.7});
  return s;
}

void run_sim(benchmark::State& state, bool dual) {
  const auto world = scene();
  sim::LidarSimConfig c;
  c.dual_return = dual;
  const double seconds = 1.0;
  const double t0 = 1'700'000'000.0;
  const sim::testing::LinearTrajectory traj(t0, t0 + seconds, {-10, 0, 1.0}, {1.0, 0, 0});
  std::uint64_t bytes = 0, packets = 0;
  for (auto _ : state) {
    sim::Hdl32eSim s(c, [&world](const sim::Ray& r, double t, double lo, double hi, sim::Hit& h) {
      return world.cast(r, t, lo, hi, h);
    });
    s.run(traj, [&](const drivers::LidarPacket& p) {
      bytes += p.size;
      benchmark::DoNotOptimize(p.bytes.data());
    });
    packets += s.data_packets() + s.position_packets();
  }
  // Sensor seconds per wall second: the real-time factor.
  state.counters["realtime_x"] = benchmark::Counter(seconds * static_cast<double>(state.iterations()),
                                                    benchmark::Counter::kIsRate);
  state.counters["packets_per_s"] = benchmark::Counter(static_cast<double>(packets), benchmark::Counter::kIsRate);
  state.SetBytesProcessed(static_cast<std::int64_t>(bytes));
}

void BM_SimLidarSingleReturn(benchmark::State& state) { run_sim(state, false); }
void BM_SimLidarDualReturn(benchmark::State& state) { run_sim(state, true); }
BENCHMARK(BM_SimLidarSingleReturn)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SimLidarDualReturn)->Unit(benchmark::kMillisecond);

#ifdef TNR_CONFIG_DIR
void BM_SimLidarWorld(benchmark::State& state, const std::string& name) {
  const sim::World world =
      sim::World::load(std::filesystem::path(TNR_CONFIG_DIR) / "worlds" / (name + ".yaml"), 3, 3);
  const auto& route = world.route();
  const Eigen::Vector3d a(route[0].x, route[0].y, world.ground_height(route[0].x, route[0].y) + 0.8);
  const Eigen::Vector3d b(route[1].x, route[1].y, a.z());
  const double seconds = 1.0, t0 = 1'700'000'000.0;
  // Along the route's first leg at 1 m/s (no rotation: the sensor's cost does not depend on it).
  const sim::testing::LinearTrajectory traj(t0, t0 + seconds, a, (b - a).normalized());
  const sim::LidarSimConfig c;
  for (auto _ : state) {
    sim::Hdl32eSim s(c, world);
    s.run(traj, [](const drivers::LidarPacket& p) { benchmark::DoNotOptimize(p.bytes.data()); });
  }
  state.counters["realtime_x"] = benchmark::Counter(seconds * static_cast<double>(state.iterations()),
                                                    benchmark::Counter::kIsRate);
}
BENCHMARK_CAPTURE(BM_SimLidarWorld, hallway, std::string("hallway"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_SimLidarWorld, terrace, std::string("terrace"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_SimLidarWorld, forest, std::string("forest"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_SimLidarWorld, underpass, std::string("underpass"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_SimLidarWorld, loop, std::string("loop"))->Unit(benchmark::kMillisecond);
#endif

}  // namespace

BENCHMARK_MAIN();
