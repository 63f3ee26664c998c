// Seed 002 (Pfaff, Triebel & Burgard), Section 6.2, Fig. 15 / Table 4, repeated: register a pair
// from random displaced starts (rotation uniform in +-5 deg, x and y uniform in +-d for the
// displacement classes d = 0.5 ... 2.5 m), 200 starts per class, with the class-aware ICP
// (seed 002 eq. 4: pairs only within a class) and the unclassified ICP on the same points.
// Scenes: the real HDL-32E pair (tests/data/koide3-fast_gicp, reference small_gicp's T) and
// simulated scans 1 m apart in the underpass, forest and hallway worlds (truth from the sim).
// Classes come from the elevation mapper (label_points over a map built from each cloud).
//
//   icp_displacement_study [OUT_DIR] [STARTS] [METRIC]   writes OUT_DIR/icp_displacement_study.csv
//   and .svg; METRIC point_to_plane (default, the seed's) or gicp (the shipped metric: files
//   icp_displacement_study_gicp.*)
#include <tbb/parallel_for.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <numbers>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "icp_sim_scan.hpp"
#include "tnr/cloud_files.hpp"
#include "tnr/localisation/icp.hpp"
#include "tnr/localisation/voxel_grid.hpp"
#include "tnr/mapping/elevation_map.hpp"

namespace {

using namespace tnr;
constexpr double kDeg = std::numbers::pi / 180.0;

mapping::FeatureCloud classified(const std::vector<Eigen::Vector3f>& pts) {
  mapping::FeatureCloud labelled(pts.size());
  mapping::ElevationMap map(mapping::ElevationMapConfig{});
  map.insert(pts, Eigen::Isometry3d::Identity());
  map.classify();
  map.label_points(pts, Eigen::Isometry3d::Identity(), labelled);
  loc::VoxelGrid g(labelled.size());
  mapping::FeatureCloud out(labelled.size());
  g.downsample(labelled, 0.25, out);
  return out;
}

struct Scene {
  std::string name;
  mapping::FeatureCloud target, source;
  Eigen::Isometry3d truth;  // T_target_source
};

struct Row {
  std::string scene;
  double d;
  bool aware;
  int runs = 0, diverged = 0;
  double mean_err = 0, ci95 = 0, mean_err_ok = 0;
};

Row study(const Scene& s, double d, bool aware, int starts, loc::ErrorMetric metric) {
  loc::IcpConfig c;
  c.metric = metric;
  c.class_aware = aware;
  c.max_correspondence_distance_m = 3.0;  // the seed's ICP had no distance gate; starts reach 2.5 m
  c.max_iterations = 60;
  // With a 3 m gate point-to-plane creeps for many iterations by less than the shipped 1 mm:
  // judge both variants fully converged.
  c.translation_epsilon_m = 1e-4;
  c.rotation_epsilon_rad = 1e-4;
  loc::IcpTarget t(c);
  t.build(s.target, 1);
  std::vector<double> err(static_cast<std::size_t>(starts));
  std::vector<char> div(static_cast<std::size_t>(starts));
  tbb::parallel_for(0, starts, [&](int i) {
    thread_local std::unique_ptr<loc::Icp> icp;
    if (!icp || icp->config().class_aware != aware) icp = std::make_unique<loc::Icp>(c);
    std::mt19937_64 rng(static_cast<std::uint64_t>(1000 * d) * 7919 + static_cast<std::uint64_t>(i));
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    Eigen::Isometry3d D = Eigen::Isometry3d::Identity();
    D.linear() = Eigen::AngleAxisd(5 * kDeg * u(rng), Eigen::Vector3d::UnitZ()).toRotationMatrix();
    D.translation() = Eigen::Vector3d(d * u(rng), d * u(rng), 0.0);
    const auto r = icp->align(t, s.source, D * s.truth, static_cast<std::uint64_t>(i));
    const Eigen::Isometry3d e = s.truth.inverse() * r.T_target_source;
    err[static_cast<std::size_t>(i)] = e.translation().norm();
    const double rot = Eigen::AngleAxisd(e.rotation()).angle();
    div[static_cast<std::size_t>(i)] = (e.translation().norm() > 0.2 || rot > 2 * kDeg) ? 1 : 0;
  });
  Row row{s.name, d, aware};
  row.runs = starts;
  double sum = 0, sum2 = 0, sum_ok = 0;
  int ok = 0;
  for (int i = 0; i < starts; ++i) {
    sum += err[static_cast<std::size_t>(i)];
    sum2 += err[static_cast<std::size_t>(i)] * err[static_cast<std::size_t>(i)];
    row.diverged += div[static_cast<std::size_t>(i)];
    if (!div[static_cast<std::size_t>(i)]) sum_ok += err[static_cast<std::size_t>(i)], ++ok;
  }
  row.mean_err = sum / starts;
  const double var = std::max(0.0, sum2 / starts - row.mean_err * row.mean_err);
  row.ci95 = 1.96 * std::sqrt(var / starts);
  row.mean_err_ok = ok ? sum_ok / ok : 0;
  return row;
}

std::vector<Eigen::Vector3f> sensor_frame(const sim::World& w, double x, double y, double yaw, std::uint64_t seed) {
  return test::cast_hdl32e_scan(w, test::sensor_pose(w, x, y, yaw), 50.0, 1800, 0.01, seed);
}

Scene sim_scene(const std::string& world_name) {
  const auto w = sim::World::load(std::string(TNR_CONFIG_DIR) + "/worlds/" + world_name + ".yaml", 1, 1);
  const auto& route = w.route();
  const double x0 = route.front().x, y0 = route.front().y;
  const double hx = route[1].x - x0, hy = route[1].y - y0, len = std::hypot(hx, hy);
  const double yaw = std::atan2(hy, hx);
  const double ax = x0 + 4.0 * hx / len, ay = y0 + 4.0 * hy / len;  // 4 m in, then 1 m further
  const double bx = ax + 1.0 * hx / len, by = ay + 1.0 * hy / len;
  Scene s;
  s.name = world_name;
  s.target = classified(sensor_frame(w, ax, ay, yaw, 1));
  s.source = classified(sensor_frame(w, bx, by, yaw + 0.02, 2));
  s.truth = test::sensor_pose(w, ax, ay, yaw).inverse() * test::sensor_pose(w, bx, by, yaw + 0.02);
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string out = argc > 1 ? argv[1] : "docs";
  const int starts = argc > 2 ? std::atoi(argv[2]) : 200;
  const std::string metric_name = argc > 3 ? argv[3] : "point_to_plane";
  if (metric_name != "point_to_plane" && metric_name != "gicp") {
    std::cerr << "METRIC must be point_to_plane or gicp, not " << metric_name << "\n";
    return 2;
  }
  const loc::ErrorMetric metric = metric_name == "gicp" ? loc::ErrorMetric::Gicp : loc::ErrorMetric::PointToPlane;
  std::vector<Scene> scenes;
  {
    const std::string dir = std::string(TNR_TEST_DATA_DIR) + "/koide3-fast_gicp/";
    Scene s;
    s.name = "real_koide3";
    s.target = classified(tools::read_cloud(dir + "251370668.pcd").points);
    s.source = classified(tools::read_cloud(dir + "251371071.pcd").points);
    s.truth = Eigen::Isometry3d(tools::read_transform(dir + "small_gicp_T_target_source.txt").T);
    scenes.push_back(std::move(s));
  }
  for (const char* w : {"underpass", "forest", "hallway"}) scenes.push_back(sim_scene(w));
  std::vector<Row> rows;
  for (const auto& s : scenes) {
    std::array<std::size_t, mapping::kPointClassCount> counts{};
    for (auto c : s.target.classes()) ++counts[mapping::index_of(c)];
    std::cerr << s.name << ": target " << s.target.size() << " points (";
    for (std::size_t c = 0; c < counts.size(); ++c) std::cerr << mapping::kPointClassNames[c] << " " << counts[c] << " ";
    std::cerr << ")\n";
    for (double d : {0.5, 1.0, 1.5, 2.0, 2.5})
      for (bool aware : {true, false}) {
        rows.push_back(study(s, d, aware, starts, metric));
        const Row& r = rows.back();
        std::fprintf(stderr, "  %-12s d=%.1f %-12s diverged %5.1f %%  mean err %.3f m (+-%.3f)\n", r.scene.c_str(), d,
                     aware ? "classified" : "unclassified", 100.0 * r.diverged / r.runs, r.mean_err, r.ci95);
      }
  }
  const std::string stem = out + "/icp_displacement_study" + (metric_name == "gicp" ? "_gicp" : "");
  std::ofstream csv(stem + ".csv");
  csv << "scene,max_translation_m,max_rotation_deg,variant,runs,diverged,divergence_pct,mean_error_m,ci95_m,mean_error_converged_m\n";
  for (const auto& r : rows)
    csv << r.scene << ',' << r.d << ",5," << (r.aware ? "classified" : "unclassified") << ',' << r.runs << ','
        << r.diverged << ',' << 100.0 * r.diverged / r.runs << ',' << r.mean_err << ',' << r.ci95 << ','
        << r.mean_err_ok << '\n';
  // SVG: one panel per scene, divergence % per displacement class, classified vs unclassified.
  const int W = 220, H = 180, pad = 40;
  std::ostringstream svg;
  svg << "<svg xmlns='http://www.w3.org/2000/svg' width='" << (W + pad) * scenes.size() + pad << "' height='" << H + 2 * pad
      << "' font-family='sans-serif' font-size='11'>\n<rect width='100%' height='100%' fill='white'/>\n";
  for (std::size_t k = 0; k < scenes.size(); ++k) {
    const int x0 = pad + static_cast<int>(k) * (W + pad), y0 = pad;
    svg << "<text x='" << x0 << "' y='" << y0 - 10 << "'>" << scenes[k].name << ": divergence %</text>\n";
    svg << "<rect x='" << x0 << "' y='" << y0 << "' width='" << W << "' height='" << H << "' fill='none' stroke='black'/>\n";
    for (int g = 0; g <= 4; ++g)
      svg << "<text x='" << x0 - 28 << "' y='" << y0 + H - g * H / 4 + 4 << "'>" << g * 25 << "</text>\n";
    int ci = 0;
    for (const auto& r : rows) {
      if (r.scene != scenes[k].name) continue;
      const int cls = ci / 2;
      const double pct = 100.0 * r.diverged / r.runs;
      const int bw = W / 12, bx = x0 + 4 + cls * (W / 5) + (r.aware ? 0 : bw);
      const int bh = static_cast<int>(pct / 100.0 * H);
      svg << "<rect x='" << bx << "' y='" << y0 + H - bh << "' width='" << bw << "' height='" << bh << "' fill='"
          << (r.aware ? "#1f77b4" : "#ff7f0e") << "'/>\n";
      if (r.aware) svg << "<text x='" << bx << "' y='" << y0 + H + 14 << "'>" << r.d << "</text>\n";
      ++ci;
    }
  }
  svg << "<rect x='" << pad << "' y='" << H + pad + 22 << "' width='10' height='10' fill='#1f77b4'/><text x='" << pad + 14
      << "' y='" << H + pad + 31 << "'>classified (class-aware, seed 002 eq. 4)</text>\n";
  svg << "<rect x='" << pad + 260 << "' y='" << H + pad + 22 << "' width='10' height='10' fill='#ff7f0e'/><text x='"
      << pad + 274 << "' y='" << H + pad + 31 << "'>unclassified; x: max translation (m), rotation +-5 deg, " << starts
      << " starts</text>\n</svg>\n";
  std::ofstream(stem + ".svg") << svg.str();
  std::cerr << "wrote " << stem << ".csv and .svg\n";
  return 0;
}
