// One scan through teach and through repeat, as the robot runs them (docs/DESIGN.md budget: a scan
// mapped and localised in < 20 ms p99 at 10 Hz on one core): de-skew, elevation map insert +
// classify + labelling, voxel grid, ICP against the node, acceptance test. Simulated hallway
// passes (`tnr sim`), decoded by the real driver; the truth stands in for the odometry.
// Reported: time per scan, and allocations per scan (must be 0 between node switches).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <ctime>
#include <memory>

#include "alloc_counter.hpp"
#include "sim_pass.hpp"
#include "test_support.hpp"
#include "tnr/teach_repeat_settings.hpp"

namespace {

using namespace tnr;

struct Fixture {
  test::TempDir dir;
  test::SimPass teach, repeat;
  tools::TeachRepeatSettings settings;
  Fixture() {
    test::run_tnr("sim --world hallway --pass teach --seconds 12 --out " + (dir / "teach").string());
    test::run_tnr("sim --world hallway --pass repeat --offset 0.5 --seconds 12 --out " + (dir / "repeat").string());
    teach = test::load_sim_pass(dir / "teach", tnr::test::config_dir());
    repeat = test::load_sim_pass(dir / "repeat", tnr::test::config_dir());
    settings = tools::load_teach_repeat_settings(std::filesystem::path(tnr::test::config_dir()) / "teach_repeat.yaml");
  }
};

// Per-scan latency in this thread's CPU time: on a shared machine wall time measures the
// neighbours; on the robot the perception thread has its core.
double thread_cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e3 + static_cast<double>(ts.tv_nsec) * 1e-6;
}

Fixture& fixture() {
  static Fixture f;
  return f;
}

void BM_TeachScan(benchmark::State& state) {
  Fixture& f = fixture();
  const auto& s = f.settings;
  std::uint64_t allocations = 0, scans = 0;
  double cpu_ms = 0;  // this thread's CPU over on_scan only
  for (auto _ : state) {
    state.PauseTiming();
    loc::TeachMapper teach(s.teach, s.icp.icp, s.local_map, s.elevation, test::sim_base_from_sensor(), 140000);
    loc::OdometryTrack track(s.odometry_buffer);
    std::size_t next = 0;
    state.ResumeTiming();
    for (const auto& scan : f.teach.scans) {
      test::feed_truth(f.teach, next, scan->info().end_time_s, track);
      test::ThreadAllocationCounter counter;
      const double t0 = thread_cpu_ms();
      teach.on_scan(*scan, track);
      cpu_ms += thread_cpu_ms() - t0;
      allocations += counter.count();  // new-node scans included: their targets build elsewhere
      ++scans;
    }
  }
  state.counters["scans"] = static_cast<double>(scans);
  state.counters["ms_per_scan"] = static_cast<double>(cpu_ms) / static_cast<double>(std::max<std::uint64_t>(scans, 1));
  state.counters["allocs_per_scan"] = static_cast<double>(allocations) / static_cast<double>(std::max<std::uint64_t>(scans, 1));
}
BENCHMARK(BM_TeachScan)->Unit(benchmark::kMillisecond)->Iterations(2)->MeasureProcessCPUTime();

void BM_RepeatScan(benchmark::State& state) {
  Fixture& f = fixture();
  const auto& s = f.settings;
  // The map: teach once, outside the timing.
  test::MemoryMap map;
  {
    loc::TeachMapper teach(s.teach, s.icp.icp, s.local_map, s.elevation, test::sim_base_from_sensor(), 140000);
    loc::OdometryTrack track(s.odometry_buffer);
    std::size_t next = 0;
    for (const auto& scan : f.teach.scans) {
      test::feed_truth(f.teach, next, scan->info().end_time_s, track);
      if (teach.on_scan(*scan, track).new_node) map.add(teach.last_node());
    }
  }
  std::uint64_t allocations = 0, switches = 0, scans = 0, localised = 0;
  std::vector<double> ms;
  ms.reserve(f.repeat.scans.size() * 4);
  for (auto _ : state) {
    state.PauseTiming();
    loc::RepeatConfig rc = s.repeat;
    rc.wait_for_next_node = true;  // a replay, as tnr repeat on captures
    loc::RepeatLocaliser rep(rc, s.icp.icp, s.local_map, s.elevation, test::sim_base_from_sensor(), 140000, map,
                             loc::TaughtPath(map.path()));
    std::string error;
    rep.start(error);
    loc::OdometryTrack track(s.odometry_buffer);
    std::size_t next = 0;
    state.ResumeTiming();
    for (const auto& scan : f.repeat.scans) {
      test::feed_truth(f.repeat, next, scan->info().end_time_s, track);
      // This thread only: the next node is loaded on the prefetcher's thread meanwhile.
      test::ThreadAllocationCounter counter;
      const double t0 = thread_cpu_ms();
      const loc::RepeatStep step = rep.on_scan(*scan, track);
      const double dt = thread_cpu_ms() - t0;
      allocations += counter.count();
      switches += step.switched_node ? 1 : 0;
      ms.push_back(dt);
      localised += step.localised;
      ++scans;
    }
  }
  std::sort(ms.begin(), ms.end());
  state.counters["cpu_ms_mean"] = [&] {
    double sum = 0;
    for (double v : ms) sum += v;
    return ms.empty() ? 0.0 : sum / static_cast<double>(ms.size());
  }();
  state.counters["cpu_ms_p99"] = ms.empty() ? 0.0 : ms[std::min(ms.size() - 1, ms.size() * 99 / 100)];
  state.counters["localised_share"] = static_cast<double>(localised) / static_cast<double>(std::max<std::uint64_t>(scans, 1));
  state.counters["allocs_per_scan"] = static_cast<double>(allocations) / static_cast<double>(std::max<std::uint64_t>(scans, 1));
  state.counters["node_switches"] = static_cast<double>(switches);
}
BENCHMARK(BM_RepeatScan)->Unit(benchmark::kMillisecond)->Iterations(2)->MeasureProcessCPUTime();

}  // namespace

BENCHMARK_MAIN();
