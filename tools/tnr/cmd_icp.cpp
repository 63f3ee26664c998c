// tnr icp --source FILE --target FILE [--init T.txt | --init-xyzrpy x,y,z,r,p,y] [--config F]
//         [--classify] [--json]
// Registers one cloud to another with the shipped ICP (config/icp.yaml) and prints
// T_target_source (p_target = T p_source), small_gicp's T_target_source.txt format.
#include <chrono>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "tnr/cli_support.hpp"
#include "tnr/cloud_files.hpp"
#include "tnr/config/config_file.hpp"
#include "tnr/icp_settings.hpp"
#include "tnr/localisation/icp.hpp"
#include "tnr/localisation/voxel_grid.hpp"
#include "tnr/mapping/elevation_map.hpp"

namespace tnr::tools {
namespace {

struct IcpOptions {
  std::string source, target, init, init_xyzrpy, config;
  bool classify = false;
  bool json = false;
};

bool parse_xyzrpy(const std::string& text, Eigen::Matrix4d& T, std::string& error) {
  std::string s = text;
  for (char& ch : s)
    if (ch == ',') ch = ' ';
  std::istringstream in(s);
  double v[6];
  for (double& x : v)
    if (!(in >> x) || !std::isfinite(x)) {
      error = "--init-xyzrpy: expected 6 numbers x,y,z,roll,pitch,yaw (metres, radians), got \"" + text + "\"";
      return false;
    }
  std::string rest;
  if (in >> rest) {
    error = "--init-xyzrpy: expected 6 numbers, got more: \"" + text + "\"";
    return false;
  }
  Eigen::Isometry3d I = Eigen::Isometry3d::Identity();
  I.linear() = (Eigen::AngleAxisd(v[5], Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(v[4], Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(v[3], Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  I.translation() = Eigen::Vector3d(v[0], v[1], v[2]);
  T = I.matrix();
  return true;
}

// The cloud as ICP input: classified by an elevation map built over it (--classify) or all
// Unknown, then voxel-downsampled.
mapping::FeatureCloud prepare(const CloudFile& file, bool classify, double voxel) {
  mapping::FeatureCloud cloud(file.points.size());
  if (classify) {
    mapping::ElevationMap map(mapping::ElevationMapConfig{});
    map.insert(file.points, Eigen::Isometry3d::Identity());
    map.classify();
    map.label_points(file.points, Eigen::Isometry3d::Identity(), cloud);
  } else {
    for (const auto& p : file.points) cloud.push(p, mapping::PointClass::Unknown);
  }
  if (!(voxel > 0)) return cloud;
  loc::VoxelGrid grid(cloud.size());
  mapping::FeatureCloud out(cloud.size());
  grid.downsample(cloud, voxel, out);
  return out;
}

nlohmann::json matrix_json(const Eigen::MatrixXd& M) {
  nlohmann::json rows = nlohmann::json::array();
  for (Eigen::Index r = 0; r < M.rows(); ++r) {
    nlohmann::json row = nlohmann::json::array();
    for (Eigen::Index c = 0; c < M.cols(); ++c) row.push_back(std::isfinite(M(r, c)) ? nlohmann::json(M(r, c)) : nlohmann::json(nullptr));
    rows.push_back(row);
  }
  return rows;
}

int run_icp(const IcpOptions& o) {
  const char* name = "icp";
  IcpSettings settings;
  try {
    settings = load_icp_settings(config_path(o.config, "icp.yaml"));
  } catch (const config::ConfigError& e) {
    return fail(name, kExitUsage, e.what());
  }
  Eigen::Matrix4d init = Eigen::Matrix4d::Identity();
  if (!o.init.empty()) {
    const TransformFile t = read_transform(o.init);
    if (!t.ok()) return fail(name, kExitUsage, o.init + ": " + t.error);
    init = t.T;
  } else if (!o.init_xyzrpy.empty()) {
    std::string error;
    if (!parse_xyzrpy(o.init_xyzrpy, init, error)) return fail(name, kExitUsage, error);
  }
  const CloudFile src = read_cloud(o.source);
  if (!src.ok()) return fail(name, kExitUsage, o.source + ": " + src.error);
  const CloudFile tgt = read_cloud(o.target);
  if (!tgt.ok()) return fail(name, kExitUsage, o.target + ": " + tgt.error);

  loc::IcpConfig cfg = settings.icp;
  if (o.classify) cfg.class_aware = true;
  const mapping::FeatureCloud source = prepare(src, o.classify, settings.voxel_m);
  const mapping::FeatureCloud target = prepare(tgt, o.classify, settings.voxel_m);
  cfg.max_source_points = std::max(cfg.max_source_points, source.size());
  cfg.max_target_points = std::max(cfg.max_target_points, target.size());

  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  loc::IcpTarget icp_target(cfg);
  const loc::IcpStatus built = icp_target.build(target, cfg.seed);
  const auto t1 = Clock::now();
  loc::Icp icp(cfg);
  Eigen::Isometry3d init_iso(init);
  const auto t2 = Clock::now();
  const loc::IcpResult r = icp.align(icp_target, source, init_iso, cfg.seed);
  const auto t3 = Clock::now();
  const double build_ms = std::chrono::duration<double, std::milli>(t1 - t0).count();
  const double time_ms = std::chrono::duration<double, std::milli>(t3 - t2).count();

  if (o.json) {
    nlohmann::json j;
    j["T"] = matrix_json(r.T_target_source.matrix());
    j["converged"] = r.converged();
    j["status"] = std::string(loc::to_string(r.status));
    j["iterations"] = r.iterations;
    j["time_ms"] = time_ms;
    j["build_ms"] = build_ms;
    j["inlier_ratio"] = r.inlier_ratio;
    j["residual"] = r.residual;
    j["correspondences"] = r.correspondences;
    j["eigenvalues"] = std::vector<double>(r.eigenvalues.data(), r.eigenvalues.data() + 6);
    j["degeneracy"] = r.degeneracy;
    j["covariance"] = matrix_json(r.covariance);
    j["target_status"] = std::string(loc::to_string(built));
    j["source_points"] = source.size();
    j["target_points"] = icp_target.size();
    j["class_aware"] = cfg.class_aware;
    j["metric"] = std::string(loc::to_string(cfg.metric));
    j["preset"] = settings.preset;
    print_json(j);
  } else {
    std::cout << format_transform(r.T_target_source.matrix());
    std::cerr << "tnr icp: " << loc::to_string(r.status) << " after " << r.iterations << " iterations, "
              << r.correspondences << " pairs, residual " << r.residual << " m, " << time_ms << " ms\n";
  }
  if (r.status == loc::IcpStatus::Converged || r.status == loc::IcpStatus::MaxIterations) return kExitOk;
  return fail(name, kExitRuntime, std::string("registration failed: ") + std::string(loc::to_string(r.status)));
}

}  // namespace

void add_icp_command(CLI::App& root, CommandList& commands) {
  auto o = std::make_shared<IcpOptions>();
  CLI::App* app = root.add_subcommand("icp", "Register a source cloud to a target cloud (prints T_target_source)");
  app->add_option("--source", o->source, "Cloud to move: PLY, PCD, CSV or pcap://FILE#N")->required();
  app->add_option("--target", o->target, "Reference cloud (same formats)")->required();
  auto* init = app->add_option("--init", o->init, "Initial T_target_source, 4x4 text (default identity)");
  auto* xyz = app->add_option("--init-xyzrpy", o->init_xyzrpy, "Initial guess x,y,z,roll,pitch,yaw (m, rad)");
  init->excludes(xyz);
  xyz->excludes(init);
  app->add_option("--config", o->config, "ICP settings YAML (default: config/icp.yaml)");
  app->add_flag("--classify", o->classify,
                "Class-aware ICP (seed 002 eq. 4): classify both clouds with an elevation map first");
  app->add_flag("--json", o->json, "Print one JSON object (T, converged, iterations, time_ms, status, ...)");
  commands.push_back({app, [o] { return run_icp(*o); }});
}

}  // namespace tnr::tools
