// The ICP (issue 6) on the real HDL-32E pair (tests/data/koide3-fast_gicp) at a 0.25 m voxel
// grid, side by side with Open3D's point-to-plane ICP on the same input (when Open3D is found),
// and LOCALISES (25 ICPs). Counters: err_*_cm / err_*_deg against both published references.
// Run on one core: taskset -c 0 build/tests/bench/bench_icp
#include <array>
#include <benchmark/benchmark.h>

#include <cmath>
#include <numbers>
#include <string>

#include "tnr/cloud_files.hpp"
#include "tnr/localisation/icp.hpp"
#include "tnr/localisation/localises.hpp"
#include "tnr/localisation/voxel_grid.hpp"
#include "voxel_grid_reference.hpp"

#ifdef TNR_HAVE_OPEN3D
#include <open3d/geometry/KDTreeSearchParam.h>
#include <open3d/geometry/PointCloud.h>
#include <open3d/pipelines/registration/Registration.h>
#include <open3d/pipelines/registration/TransformationEstimation.h>
#endif

namespace {

using namespace tnr;

struct Pair {
  mapping::FeatureCloud raw_target, raw_source, target, source;
  Eigen::Isometry3d relative, small_gicp;
};

mapping::FeatureCloud cloud_of(const std::string& file) {
  const auto c = tools::read_cloud(file);
  mapping::FeatureCloud out(c.points.size());
  for (const auto& p : c.points) out.push(p, mapping::PointClass::Unknown);
  return out;
}

const Pair& pair() {
  static const Pair p = [] {
    const std::string d = std::string(TNR_TEST_DATA_DIR) + "/koide3-fast_gicp/";
    Pair q;
    q.raw_target = cloud_of(d + "251370668.pcd");
    q.raw_source = cloud_of(d + "251371071.pcd");
    loc::VoxelGrid g(200000);
    q.target = mapping::FeatureCloud(q.raw_target.size());
    q.source = mapping::FeatureCloud(q.raw_source.size());
    g.downsample(q.raw_target, 0.25, q.target);
    g.downsample(q.raw_source, 0.25, q.source);
    q.relative = Eigen::Isometry3d(tools::read_transform(d + "relative.txt").T);
    q.small_gicp = Eigen::Isometry3d(tools::read_transform(d + "small_gicp_T_target_source.txt").T);
    return q;
  }();
  return p;
}

void accuracy(benchmark::State& state, const Eigen::Isometry3d& T) {
  const auto err = [](const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, double& t, double& r) {
    const Eigen::Isometry3d d = a.inverse() * b;
    t = d.translation().norm() * 100.0;
    r = Eigen::AngleAxisd(d.rotation()).angle() * 180.0 / std::numbers::pi;
  };
  double t1, r1, t2, r2;
  err(T, pair().relative, t1, r1);
  err(T, pair().small_gicp, t2, r2);
  state.counters["err_relative_cm"] = t1;
  state.counters["err_relative_deg"] = r1;
  state.counters["err_small_gicp_cm"] = t2;
  state.counters["err_small_gicp_deg"] = r2;
}

// Both raw scans of the pair through a grid: tnr's (hashed), and as a peer the same grid by
// sorting every point's key (tnr's until 2026-12-18, the same output).
template <class Grid>
void voxelise_both(benchmark::State& state) {
  Grid g(200000);
  mapping::FeatureCloud out(200000);
  for (auto _ : state) {
    g.downsample(pair().raw_target, 0.25, out);
    g.downsample(pair().raw_source, 0.25, out);
    benchmark::DoNotOptimize(out.size());
  }
  state.counters["target_points"] = static_cast<double>(pair().target.size());
  state.counters["source_points"] = static_cast<double>(pair().source.size());
}
void BM_VoxelGrid_both(benchmark::State& state) { voxelise_both<loc::VoxelGrid>(state); }
void BM_VoxelGrid_both_SortEveryPoint(benchmark::State& state) { voxelise_both<test::SortedVoxelGrid>(state); }
BENCHMARK(BM_VoxelGrid_both)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_VoxelGrid_both_SortEveryPoint)->Unit(benchmark::kMillisecond);

loc::IcpConfig config_for(int metric) {
  loc::IcpConfig c;
  if (metric == 1) c.metric = loc::ErrorMetric::PointToPoint;
  if (metric == 2) c = loc::seed000_preset();
  if (metric == 3) c.metric = loc::ErrorMetric::Gicp, c.normal_method = loc::NormalMethod::Knn;  // shipped
  if (metric == 5) c.metric = loc::ErrorMetric::Gicp;  // GICP on radius neighbourhoods
  if (metric == 4) c.normal_method = loc::NormalMethod::Knn;  // the previous point-to-plane normals
  return c;
}

void BM_Tnr_TargetBuild(benchmark::State& state) {
  const auto c = config_for(static_cast<int>(state.range(0)));
  loc::IcpTarget t(c);
  for (auto _ : state) benchmark::DoNotOptimize(t.build(pair().target, 1));
}
BENCHMARK(BM_Tnr_TargetBuild)->Arg(0)->Arg(1)->Arg(3)->Unit(benchmark::kMillisecond);

// Registration with the target built once (as the localiser does per map node); with
// `prepared`, the source's geometry too (as small_gicp's align() after preprocess_points(), and
// as LOCALISES runs its P ICPs on one reading), otherwise computed inside each call (a scan).
// Two builds of the target, used in turn: an Icp keeps what it learnt about the target it
// searched last (its pairs), and one registration repeated on one build would measure a
// second solve of the same problem, not a registration.
void run_align(benchmark::State& state, bool prepared) {
  const auto c = config_for(static_cast<int>(state.range(0)));
  std::array<loc::IcpTarget, 2> t{loc::IcpTarget(c), loc::IcpTarget(c)};
  for (auto& ti : t) ti.build(pair().target, 1);
  loc::Icp icp(c);
  if (prepared) icp.prepare_source(pair().source);
  loc::IcpResult r;
  std::size_t k = 0;
  for (auto _ : state) {
    r = icp.align(t[k++ & 1], pair().source, Eigen::Isometry3d::Identity(), 1);
    benchmark::DoNotOptimize(r.iterations);
  }
  state.counters["iterations"] = r.iterations;
  state.counters["converged"] = r.converged();
  accuracy(state, r.T_target_source);
}
void BM_Tnr_Align(benchmark::State& state) { run_align(state, false); }
BENCHMARK(BM_Tnr_Align)->Arg(0)->Arg(1)->Arg(2)->Arg(3)->Arg(4)->Arg(5)->Unit(benchmark::kMillisecond);
void BM_Tnr_AlignPrepared(benchmark::State& state) { run_align(state, true); }
BENCHMARK(BM_Tnr_AlignPrepared)->Arg(0)->Arg(3)->Unit(benchmark::kMillisecond);

// The source's neighbourhood geometry (normals, GICP covariances) alone: once per scan.
void BM_Tnr_PrepareSource(benchmark::State& state) {
  const auto c = config_for(static_cast<int>(state.range(0)));
  loc::Icp icp(c);
  for (auto _ : state) {
    icp.prepare_source(pair().source);
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_Tnr_PrepareSource)->Arg(0)->Arg(3)->Unit(benchmark::kMillisecond);

// Everything from the voxelised clouds: target normals and kd-tree, then registration.
void BM_Tnr_BuildAndAlign(benchmark::State& state) {
  const auto c = config_for(static_cast<int>(state.range(0)));
  loc::IcpTarget t(c);
  loc::Icp icp(c);
  loc::IcpResult r;
  for (auto _ : state) {
    t.build(pair().target, 1);
    r = icp.align(t, pair().source, Eigen::Isometry3d::Identity(), 1);
    benchmark::DoNotOptimize(r.iterations);
  }
  accuracy(state, r.T_target_source);
}
BENCHMARK(BM_Tnr_BuildAndAlign)->Arg(0)->Arg(3)->Unit(benchmark::kMillisecond);

// Args: threads, metric (0 point-to-plane, 3 gicp), correspondence gate in dm (10: the shipped
// config/icp.yaml's 1 m, as the pruner runs it; 20: 2 m, the figure recorded before). Two target
// builds in turn, as above: the P runs of one call share what they learn about the target, a
// next call starts afresh.
void BM_Tnr_Localises25(benchmark::State& state) {
  loc::IcpConfig c = config_for(static_cast<int>(state.range(1)));
  c.max_correspondence_distance_m = 0.1 * static_cast<double>(state.range(2));
  std::array<loc::IcpTarget, 2> t{loc::IcpTarget(c), loc::IcpTarget(c)};
  for (auto& ti : t) ti.build(pair().target, 1);
  loc::LocalisesConfig lc;
  lc.threads = static_cast<int>(state.range(0));
  loc::Localises L(c, lc);
  loc::LocalisesResult r;
  std::size_t k = 0;
  for (auto _ : state) {
    r = L.run(t[k++ & 1], pair().source, pair().small_gicp);
    benchmark::DoNotOptimize(r.localises);
  }
  state.counters["localises"] = r.localises;
  state.counters["max_e_t_cm"] = r.max_e_t * 100;
  state.counters["icp_calls"] = r.icp_calls;
}
BENCHMARK(BM_Tnr_Localises25)
    ->Args({1, 0, 20})
    ->Args({1, 3, 20})
    ->Args({2, 3, 20})
    ->Args({1, 0, 10})
    ->Args({1, 3, 10})
    ->Args({2, 3, 10})
    ->Unit(benchmark::kMillisecond);

#ifdef TNR_HAVE_OPEN3D
std::shared_ptr<open3d::geometry::PointCloud> o3d_cloud(const mapping::FeatureCloud& c) {
  auto pc = std::make_shared<open3d::geometry::PointCloud>();
  for (const auto& p : c.points()) pc->points_.push_back(p.cast<double>());
  return pc;
}

void BM_Open3D_Normals(benchmark::State& state) {
  auto t = o3d_cloud(pair().target);
  for (auto _ : state) t->EstimateNormals(open3d::geometry::KDTreeSearchParamKNN(10));
}
BENCHMARK(BM_Open3D_Normals)->Unit(benchmark::kMillisecond);

// Open3D registration_icp, point-to-plane, same input, same 1 m correspondence distance; the
// target's normals estimated once outside the loop (its kd-tree is built inside each call).
void BM_Open3D_PointToPlane(benchmark::State& state) {
  auto t = o3d_cloud(pair().target);
  auto s = o3d_cloud(pair().source);
  t->EstimateNormals(open3d::geometry::KDTreeSearchParamKNN(10));
  namespace reg = open3d::pipelines::registration;
  reg::RegistrationResult r;
  for (auto _ : state) {
    r = reg::RegistrationICP(*s, *t, 1.0, Eigen::Matrix4d::Identity(), reg::TransformationEstimationPointToPlane(),
                             reg::ICPConvergenceCriteria(1e-6, 1e-6, 40));
    benchmark::DoNotOptimize(r.fitness_);
  }
  state.counters["fitness"] = r.fitness_;
  accuracy(state, Eigen::Isometry3d(r.transformation_));
}
BENCHMARK(BM_Open3D_PointToPlane)->Unit(benchmark::kMillisecond);
#endif

}  // namespace

BENCHMARK_MAIN();
