// World::cast speed: one full HDL-32E revolution (2170 firings x 32 lasers) from the route's
// start in each world. The real sensor makes ~700k rays/s; the simulator must run > 5x real
// time on one core, so a world must stay well above 3.5 M casts/s.
#include <benchmark/benchmark.h>

#include <cmath>
#include <filesystem>
#include <numbers>
#include <vector>

#include "world.hpp"

namespace {

std::vector<tnr::sim::Ray> revolution(const tnr::sim::World& w) {
  const auto& start = w.route().front();
  const Eigen::Vector3d o(start.x, start.y, w.ground_height(start.x, start.y) + 0.8);  // lidar on the Husky
  std::vector<tnr::sim::Ray> rays;
  rays.reserve(2170 * 32);
  for (int f = 0; f < 2170; ++f) {
    const double az = 2 * std::numbers::pi * f / 2170;
    for (int l = 0; l < 32; ++l) {
      const double el = (-30.67 + l * 41.34 / 31) * std::numbers::pi / 180;  // HDL-32E: -30.67 .. +10.67 deg
      rays.push_back({o, {std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el)}});
    }
  }
  return rays;
}

void BM_Revolution(benchmark::State& state, const char* name) {
  const tnr::sim::World w =
      tnr::sim::World::load(std::filesystem::path(TNR_CONFIG_DIR) / "worlds" / (std::string(name) + ".yaml"), 1, 1);
  const std::vector<tnr::sim::Ray> rays = revolution(w);
  tnr::sim::Hit hit;
  double t = 1.7e9;
  for (auto _ : state) {
    int hits = 0;
    for (const auto& r : rays) hits += w.cast(r, t, 0.3, 100.0, hit);
    benchmark::DoNotOptimize(hits);
    t += 0.1;
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(rays.size()));
  state.counters["casts/s"] = benchmark::Counter(static_cast<double>(state.iterations() * rays.size()),
                                                  benchmark::Counter::kIsRate);
}

BENCHMARK_CAPTURE(BM_Revolution, hallway, "hallway")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Revolution, terrace, "terrace")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Revolution, forest, "forest")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Revolution, underpass, "underpass")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Revolution, loop, "loop")->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
