// tnr elevation --cloud FILE | --scan pcap://FILE#N [--origin x,y,z | --pose FILE] [--resolution R]
//               [--size S] --out GRID.csv [--png MAP.png] [--config F] [--json]
// Builds the extended elevation map (seed 002) of one cloud and writes its observed cells.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "tnr/cli_support.hpp"
#include "tnr/cloud_files.hpp"
#include "tnr/config/config_file.hpp"
#include "tnr/elevation_output.hpp"
#include "tnr/elevation_settings.hpp"

namespace tnr::tools {
namespace {

struct ElevationOptions {
  std::string cloud, scan, origin, pose, out, png, config;
  std::optional<double> resolution, size;
  bool json = false;
};

// "x,y,z": three finite numbers.
bool parse_origin(const std::string& s, Eigen::Vector3d& out) {
  std::stringstream in(s);
  std::string part;
  int k = 0;
  while (std::getline(in, part, ',')) {
    if (k == 3) return false;
    char* end = nullptr;
    const double v = std::strtod(part.c_str(), &end);
    if (part.empty() || end != part.c_str() + part.size() || !std::isfinite(v)) return false;
    out[k++] = v;
  }
  return k == 3;
}

// The picture of tnr/elevation_output.hpp, with the sensor's cell marked as a cross.
std::string draw_png(const mapping::ElevationMap& map, const std::string& path) {
  ElevationPicture p = draw_elevation(map);
  const int c = p.margin + (p.cells / 2) * p.cell_px + p.cell_px / 2;
  p.image.line(c - 6, c, c + 6, c, {0, 0, 0});
  p.image.line(c, c - 6, c, c + 6, {0, 0, 0});
  return p.image.write(path);
}

int run_elevation(const ElevationOptions& o) {
  const char* name = "elevation";
  if (o.cloud.empty() == o.scan.empty()) return fail(name, kExitUsage, "give exactly one of --cloud FILE or --scan pcap://FILE#N");
  if (!o.origin.empty() && !o.pose.empty()) return fail(name, kExitUsage, "give --origin or --pose, not both");
  ElevationSettings settings;
  try {
    settings = load_elevation_settings(config_path(o.config, "elevation.yaml"));
  } catch (const config::ConfigError& e) {
    return fail(name, kExitUsage, e.what());
  }
  auto& mc = settings.map;
  if (o.resolution) {
    if (!(*o.resolution >= 0.02 && *o.resolution <= 2.0)) return fail(name, kExitUsage, "--resolution must be in [0.02, 2] m");
    mc.resolution_m = *o.resolution;
  }
  if (o.size) {
    if (!(*o.size >= 1.0 && *o.size <= 400.0)) return fail(name, kExitUsage, "--size must be in [1, 400] m");
    mc.size_m = *o.size;
  }
  if (mc.size_m / mc.resolution_m > 4000.0) return fail(name, kExitUsage, "--size / --resolution gives more than 4000 cells per side");
  if (mc.size_m < 4 * mc.resolution_m) return fail(name, kExitUsage, "--size must be at least 4 cells");

  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  if (!o.origin.empty()) {
    Eigen::Vector3d xyz;
    if (!parse_origin(o.origin, xyz)) return fail(name, kExitUsage, "--origin: expected x,y,z (three numbers), got \"" + o.origin + "\"");
    T.translation() = xyz;
  }
  if (!o.pose.empty()) {
    const TransformFile tf = read_transform(o.pose);
    if (!tf.ok()) return fail(name, kExitUsage, "--pose " + o.pose + ": " + tf.error);
    T.matrix() = tf.T;
  }
  const std::string source = o.cloud.empty() ? o.scan : o.cloud;
  if (!o.scan.empty() && !o.scan.starts_with("pcap://"))
    return fail(name, kExitUsage, "--scan: expected pcap://FILE#N, got \"" + o.scan + "\"");
  const CloudFile cloud = read_cloud(source);
  if (!cloud.ok()) return fail(name, kExitUsage, cloud.error);

  mapping::ElevationMap map(mc);
  map.move_to(T.translation().head<2>());
  const auto t0 = std::chrono::steady_clock::now();
  const mapping::InsertStats st = map.insert(cloud.points, T);
  const auto t1 = std::chrono::steady_clock::now();
  map.classify();
  const auto t2 = std::chrono::steady_clock::now();

  std::ofstream csv(o.out);
  if (!csv) return fail(name, kExitRuntime, "cannot write " + o.out);
  write_cells_csv(map, csv);
  csv.close();
  if (!csv) return fail(name, kExitRuntime, "cannot write " + o.out);
  if (!o.png.empty()) {
    const std::string err = draw_png(map, o.png);
    if (!err.empty()) return fail(name, kExitRuntime, err);
  }

  const auto counts = map.class_counts();
  const double insert_ms = std::chrono::duration<double, std::milli>(t1 - t0).count();
  const double classify_ms = std::chrono::duration<double, std::milli>(t2 - t1).count();
  if (o.json) {
    nlohmann::json j;
    j["source"] = source;
    j["format"] = cloud.format;
    j["points"] = cloud.points.size();
    j["dropped_invalid"] = cloud.dropped_invalid + st.invalid;
    j["inserted"] = st.inserted;
    j["out_of_range"] = st.out_of_range;
    j["outside_grid"] = st.outside_grid;
    j["resolution"] = map.config().resolution_m;
    j["size"] = map.cells_per_side() * map.config().resolution_m;
    j["cells_per_side"] = map.cells_per_side();
    j["observed_cells"] = map.observed_cells();
    nlohmann::json classes;
    for (std::size_t k = 0; k < mapping::kPointClassCount; ++k) classes[std::string(mapping::kPointClassNames[k])] = counts[k];
    j["classes"] = classes;
    j["footprint_bytes"] = map.footprint_bytes();
    j["insert_ms"] = insert_ms;
    j["classify_ms"] = classify_ms;
    j["time_ms"] = insert_ms + classify_ms;
    j["out"] = o.out;
    if (!o.png.empty()) j["png"] = o.png;
    print_json(j);
  } else {
    std::cout << "mapped " << st.inserted << " of " << cloud.points.size() << " points into " << map.observed_cells()
              << " cells (" << map.cells_per_side() << " x " << map.cells_per_side() << " at " << map.config().resolution_m
              << " m) in " << insert_ms + classify_ms << " ms -> " << o.out << '\n';
    for (std::size_t k = 0; k < mapping::kPointClassCount; ++k)
      std::cout << "  " << mapping::kPointClassNames[k] << ": " << counts[k] << '\n';
  }
  return kExitOk;
}

}  // namespace

void add_elevation_command(CLI::App& root, CommandList& commands) {
  auto o = std::make_shared<ElevationOptions>();
  CLI::App* app = root.add_subcommand("elevation", "Build the extended elevation map (seed 002) of one cloud or scan");
  app->add_option("--cloud", o->cloud, "Cloud file: PLY, PCD or CSV with x,y,z (sensor frame)");
  app->add_option("--scan", o->scan, "One scan of a capture: pcap://FILE#N (N from 0)");
  app->add_option("--origin", o->origin, "The sensor's position in the map frame: x,y,z (m); default 0,0,0");
  app->add_option("--pose", o->pose, "The sensor's 6-DoF pose T_map_sensor: a 4x4 matrix in a text file");
  app->add_option("--resolution", o->resolution, "Cell side in metres (default: config grid.resolution)");
  app->add_option("--size", o->size, "Grid side in metres (default: config grid.size)");
  app->add_option("--out", o->out, "GRID.csv: one row per observed cell")->required();
  app->add_option("--png", o->png, "MAP.png: the classes by colour, with legend and scale bar");
  app->add_option("--config", o->config, "Elevation settings YAML (default: config/elevation.yaml)");
  app->add_flag("--json", o->json, "Print one JSON summary on stdout");
  commands.push_back({app, [o] { return run_elevation(*o); }});
}

}  // namespace tnr::tools
