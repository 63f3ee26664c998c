// The *.tnrmap store: time to write and to load one node, and bytes per node, for realistic
// nodes of ~20k classified points: the synthetic teach-pass node of the tests, and one made
// from a real HDL-32E scan (koide3 251370668.pcd, every 3rd valid point, classed by height).
#include <benchmark/benchmark.h>

#include <filesystem>
#include <random>

#include "../unit/map_store_fixtures.hpp"
#include "tnr/cloud_files.hpp"
#include "tnr/mapping/map_store.hpp"

using namespace tnr::mapping;

namespace {

constexpr std::size_t kPoints = 20000;

MapNode real_node(std::uint32_t id) {
  const auto cloud = tnr::tools::read_cloud(std::string(TNR_TEST_DATA_DIR) + "/koide3-fast_gicp/251370668.pcd");
  MapNode n = tnr::test::make_map_node(id, 0);
  n.local_map = FeatureCloud(cloud.points.size() / 3 + 1);
  for (std::size_t i = 0; i < cloud.points.size(); i += 3) {
    const Eigen::Vector3f& p = cloud.points[i];
    const PointClass c = p.z() < -1.2f ? PointClass::Traversable : p.z() > 0.5f ? PointClass::Vertical : PointClass::Above;
    // The mapper's variance grows with range (seed 002 eq. 2): sigma 1 cm at 10 m.
    n.local_map.push(p, c, 1e-6f * p.squaredNorm());
  }
  return n;
}

MapNode make(bool real, std::uint32_t id) { return real ? real_node(id) : tnr::test::make_map_node(id, kPoints); }

std::filesystem::path scratch(const char* name) {
  auto dir = std::filesystem::temp_directory_path() / "tnr_bench_map_store";
  std::filesystem::create_directories(dir);
  return dir / name;
}

// One node: encoded, checksummed and inserted (the commit with its fsync is outside the loop).
void BM_WriteNode(benchmark::State& state) {
  const bool real = state.range(0) != 0;
  MapNode node = make(real, 0);
  const auto path = scratch("write.tnrmap");
  MapWriter w;
  if (!w.open(path, MapMetadata{}).ok()) return state.SkipWithError("cannot open");
  std::uint32_t id = 0;
  for (auto _ : state) {
    node.id = id++;
    if (!w.add_node(node).ok()) return state.SkipWithError("add_node failed");
  }
  w.commit();  // after the loop: not timed
  MapReader r;
  r.open(path);
  state.counters["points"] = static_cast<double>(node.local_map.size());
  state.counters["bytes_per_node"] = static_cast<double>(r.file_bytes()) / static_cast<double>(id);
  state.counters["blob_bytes"] = static_cast<double>(r.nodes().front().blob_bytes);
  state.counters["raw_bytes"] = 17.0 * static_cast<double>(node.local_map.size());
  std::filesystem::remove(path);
}
BENCHMARK(BM_WriteNode)->Arg(0)->Arg(1)->ArgNames({"real"})->Unit(benchmark::kMillisecond);

// A whole 20-node map: open, 20 nodes, 19 edges, commit (fsync + rename); time per node.
void BM_WriteMap20(benchmark::State& state) {
  auto map = tnr::test::make_map(20, kPoints);
  const auto path = scratch("map20.tnrmap");
  for (auto _ : state)
    if (!write_map(path, map).ok()) return state.SkipWithError("write_map failed");
  state.counters["cpu_s_per_node"] =
      benchmark::Counter(20, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  std::filesystem::remove(path);
}
BENCHMARK(BM_WriteMap20)->Unit(benchmark::kMillisecond);

// One node loaded from a 20-node map: the blob read, CRC-32 checked, inflated, decoded.
void BM_LoadNode(benchmark::State& state) {
  const bool real = state.range(0) != 0;
  TopometricMap map;
  for (std::uint32_t i = 0; i < 20; ++i) map.nodes.push_back(make(real, i));
  const auto path = scratch("load.tnrmap");
  if (!write_map(path, map).ok()) return state.SkipWithError("write_map failed");
  MapReader r;
  if (!r.open(path).ok()) return state.SkipWithError("open failed");
  MapNode node;
  std::uint32_t id = 0;
  for (auto _ : state) {
    if (!r.load_node(id, node).ok()) return state.SkipWithError("load_node failed");
    id = (id + 7) % 20;
    benchmark::DoNotOptimize(node.local_map.points().data());
  }
  state.counters["bytes_per_node"] = static_cast<double>(r.file_bytes()) / 20.0;
  std::filesystem::remove(path);
}
BENCHMARK(BM_LoadNode)->Arg(0)->Arg(1)->ArgNames({"real"})->Unit(benchmark::kMillisecond);

// Opening a 100-node map: header, checksums of metadata / node index / edges; no blobs.
void BM_OpenMap100(benchmark::State& state) {
  const auto path = scratch("open.tnrmap");
  if (!write_map(path, tnr::test::make_map(100, kPoints)).ok()) return state.SkipWithError("write_map failed");
  for (auto _ : state) {
    MapReader r;
    if (!r.open(path).ok()) return state.SkipWithError("open failed");
    benchmark::DoNotOptimize(r.nodes().data());
  }
  std::filesystem::remove(path);
}
BENCHMARK(BM_OpenMap100)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
