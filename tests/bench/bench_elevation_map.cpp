// The elevation mapper on one real HDL-32E scan (koide3/fast_gicp 251370668.pcd: 69,088 points,
// 64,056 valid): insert + classify per scan, and the feature extraction for ICP. Goal (issue 5):
// < 3 ms per scan on one core, zero allocations. Run pinned: taskset -c 0 bench_elevation_map.
#include <benchmark/benchmark.h>

#include <atomic>
#include <cstdlib>
#include <new>
#include <string>

#include "tnr/cloud_files.hpp"
#include "tnr/elevation_settings.hpp"
#include "tnr/mapping/elevation_map.hpp"

// Counts every operator new in this program (the allocations counter). A helper does the
// malloc, as tests/support/alloc_counter.cpp does, so GCC's mismatched-new-delete check is quiet.
namespace {
std::atomic<std::uint64_t> g_allocations{0};
void* counted_alloc(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
}  // namespace
void* operator new(std::size_t n) { return counted_alloc(n); }
void* operator new[](std::size_t n) { return counted_alloc(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace {

const std::vector<Eigen::Vector3f>& scan() {
  static const auto cloud = tnr::tools::read_cloud(TNR_TEST_DATA_DIR "/koide3-fast_gicp/251370668.pcd");
  if (!cloud.ok()) std::abort();
  return cloud.points;
}

tnr::mapping::ElevationMapConfig shipped() {
  return tnr::tools::load_elevation_settings(TNR_CONFIG_DIR "/elevation.yaml").map;
}

// Each iteration: the robot moved 0.1 m, the grid follows, one full scan is fused and the
// touched cells reclassified (the per-scan work of the perception thread).
void BM_InsertAndClassify(benchmark::State& state) {
  const auto& pts = scan();
  tnr::mapping::ElevationMap map(shipped());
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  map.insert(pts, T);
  map.classify();
  const std::uint64_t before = g_allocations.load();
  double x = 0;
  for (auto _ : state) {
    x += 0.1;
    T.translation().x() = x;
    map.move_to(T.translation().head<2>());
    benchmark::DoNotOptimize(map.insert(pts, T));
    map.classify();
  }
  state.counters["allocs_per_scan"] = static_cast<double>(g_allocations.load() - before) / static_cast<double>(state.iterations());
  state.counters["points/s"] = benchmark::Counter(static_cast<double>(pts.size()) * static_cast<double>(state.iterations()),
                                                  benchmark::Counter::kIsRate);
  state.counters["footprint_MiB"] = static_cast<double>(map.footprint_bytes()) / 1048576.0;
}
BENCHMARK(BM_InsertAndClassify)->Unit(benchmark::kMillisecond);

void BM_InsertOnly(benchmark::State& state) {
  const auto& pts = scan();
  tnr::mapping::ElevationMap map(shipped());
  for (auto _ : state) {
    state.PauseTiming();
    map.clear();
    state.ResumeTiming();
    benchmark::DoNotOptimize(map.insert(pts, Eigen::Isometry3d::Identity()));
  }
  state.counters["points/s"] = benchmark::Counter(static_cast<double>(pts.size()) * static_cast<double>(state.iterations()),
                                                  benchmark::Counter::kIsRate);
}
BENCHMARK(BM_InsertOnly)->Unit(benchmark::kMillisecond);

void BM_ExtractFeatures(benchmark::State& state) {
  const auto& pts = scan();
  tnr::mapping::ElevationMap map(shipped());
  map.insert(pts, Eigen::Isometry3d::Identity());
  map.classify();
  tnr::mapping::FeatureCloud out(6000);
  const std::uint64_t before = g_allocations.load();
  std::uint64_t seed = 0;
  for (auto _ : state) {
    out.clear();
    benchmark::DoNotOptimize(map.extract_features(out, ++seed));
  }
  state.counters["allocs"] = static_cast<double>(g_allocations.load() - before) / static_cast<double>(state.iterations());
  state.counters["features"] = static_cast<double>(out.size());
  // Cells per class of the real scan: an optimisation of the mapper must leave these (all but
  // rounding) as they were.
  const auto counts = map.class_counts();
  for (std::size_t k = 0; k < tnr::mapping::kPointClassCount; ++k)
    state.counters[std::string("n_") + std::string(tnr::mapping::kPointClassNames[k])] =
        static_cast<double>(counts[k]);
}
BENCHMARK(BM_ExtractFeatures)->Unit(benchmark::kMillisecond);

void BM_LabelPoints(benchmark::State& state) {
  const auto& pts = scan();
  tnr::mapping::ElevationMap map(shipped());
  map.insert(pts, Eigen::Isometry3d::Identity());
  map.classify();
  tnr::mapping::FeatureCloud out(pts.size());
  for (auto _ : state) {
    out.clear();
    benchmark::DoNotOptimize(map.label_points(pts, Eigen::Isometry3d::Identity(), out));
  }
  state.counters["points/s"] = benchmark::Counter(static_cast<double>(pts.size()) * static_cast<double>(state.iterations()),
                                                  benchmark::Counter::kIsRate);
}
BENCHMARK(BM_LabelPoints)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
