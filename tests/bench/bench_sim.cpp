// The whole route simulation, one core: the base driving the route (driver + firmware model
// at 1 kHz physics) and the HDL-32E ray-cast at every firing, packets encoded, for 5 s of a
// world. Reports the real-time factor (simulated seconds per wall second; goal >= 5).
#include <benchmark/benchmark.h>

#include <filesystem>

#include "hdl32e_sim.hpp"
#include "route_sim.hpp"
#include "world.hpp"

namespace {

void run(benchmark::State& state, const char* world_name) {
  const auto world = tnr::sim::World::load(std::filesystem::path(TNR_CONFIG_DIR) / "worlds" / (std::string(world_name) + ".yaml"), 1, 1);
  tnr::sim::RouteSimConfig rc;
  rc.seconds = 5.0;
  double simulated = 0;
  std::uint64_t packets = 0;
  for (auto _ : state) {
    const auto route = tnr::sim::simulate_route(world, rc, tnr::drivers::BaseDriverConfig{},
                                                [](const tnr::fw::can::Frame&, double) {});
    tnr::sim::Hdl32eSim lidar(tnr::sim::LidarSimConfig{}, world);
    lidar.run(*route.trajectory, [&](const tnr::drivers::LidarPacket& p) { benchmark::DoNotOptimize(p.bytes[0]); });
    simulated += route.trajectory->end_s() - route.trajectory->start_s();
    packets += lidar.data_packets();
  }
  state.counters["sim_s_per_s"] = benchmark::Counter(simulated, benchmark::Counter::kIsRate);
  state.counters["packets/s"] = benchmark::Counter(static_cast<double>(packets), benchmark::Counter::kIsRate);
}

}  // namespace

BENCHMARK_CAPTURE(run, hallway, "hallway")->Unit(benchmark::kSecond)->Iterations(2);
BENCHMARK_CAPTURE(run, terrace, "terrace")->Unit(benchmark::kSecond)->Iterations(2);
BENCHMARK_CAPTURE(run, forest, "forest")->Unit(benchmark::kSecond)->Iterations(2);
BENCHMARK_CAPTURE(run, underpass, "underpass")->Unit(benchmark::kSecond)->Iterations(2);
BENCHMARK_CAPTURE(run, loop, "loop")->Unit(benchmark::kSecond)->Iterations(2);
BENCHMARK_MAIN();
