// tnr map export MAP.tnrmap --out GRID.csv --png MAP.png [--chain DENSE.tnrmap] [--odometry BASE.candump]
//                [--resolution R] [--margin M] [--config F] [--json]
// The global elevation map of a taught route (issue #16; seed 002 Figs. 8, 10-11): every node's
// local map fused at the node's pose (after loop closing when MAP is a `tnr loopclose` output)
// into one extended elevation map over the route's bounding box, classified, written as the
// cells' CSV of `tnr elevation` and a picture of the classes with the trajectories drawn on it.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <numbers>
#include <nlohmann/json.hpp>
#include <optional>

#include "tnr/base_bus.hpp"
#include "tnr/cli_support.hpp"
#include "tnr/localisation/odometry_track.hpp"
#include "tnr/config/config_file.hpp"
#include "tnr/elevation_output.hpp"
#include "tnr/elevation_settings.hpp"
#include "tnr/mapping/map_store.hpp"
#include "tnr/odom_replay.hpp"

namespace tnr::tools {
namespace {

// The grid's limit (as `tnr elevation` and elevation.yaml: 4000 cells a side, 1 GiB of cells).
constexpr int kMapExportMaxCells = 4000;
constexpr double kMapExportMaxResolution = 2.0;
// The picture: one pixel per block of cells beyond this many pixels a side.
constexpr int kMapExportMaxSidePx = 1600;

constexpr Rgb kMapNodesColour{210, 30, 30}, kChainColour{110, 110, 110}, kOdometryColour{30, 60, 220};

struct MapExportOptions {
  std::string map, out, png, chain, odometry, config;
  std::optional<double> resolution;
  double margin = 10.0;
  double max_range = 0;  // 0: every point
  bool json = false;
};

// T's planar part (x, y, yaw), as the wheel odometry's frames are.
Eigen::Isometry3d export_planar(const Eigen::Isometry3d& T) {
  const Eigen::Matrix3d& R = T.linear();
  return loc::planar_pose(T.translation().x(), T.translation().y(), std::atan2(R(1, 0), R(0, 0)));
}

// The positions of a map's nodes (map frame, x y).
std::vector<Eigen::Vector2d> export_node_positions(const mapping::MapReader& reader) {
  std::vector<Eigen::Vector2d> xy;
  xy.reserve(reader.nodes().size());
  for (const auto& n : reader.nodes()) xy.push_back(n.pose.translation().head<2>());
  return xy;
}

// A polyline two pixels wide; segments with an end off the map square are left out.
void draw_export_track(ElevationPicture& p, const std::vector<Eigen::Vector2d>& xy, Rgb c) {
  for (std::size_t k = 0; k + 1 < xy.size(); ++k) {
    const auto [x0, y0] = p.pixel(xy[k]);
    const auto [x1, y1] = p.pixel(xy[k + 1]);
    if (!p.inside_square(x0, y0) || !p.inside_square(x1, y1)) continue;
    p.image.line(x0, y0, x1, y1, c);
    if (p.inside_square(x0 + 1, y0) && p.inside_square(x1 + 1, y1)) p.image.line(x0 + 1, y0, x1 + 1, y1, c);
  }
}

void export_legend_entry(ElevationPicture& p, int& y, Rgb c, const std::string& label) {
  p.image.fill_rect(p.legend_x, y + 4, p.legend_x + 10, y + 6, c);
  p.image.text(p.legend_x + 16, y + 2, label, {0, 0, 0}, 1);
  y += 16;
}


// The voxel of the ICP input grid the map was taught with (its stored icp.yaml, `input.voxel`),
// or 0 when the map does not say (or says it unreadably: the export then keeps elevation.yaml's).
double local_map_voxel_m(const mapping::MapMetadata& meta) {
  if (meta.icp_config.empty()) return 0.0;
  try {
    auto cfg = config::ConfigFile::parse(meta.icp_config, "the map's icp.yaml");
    auto input = cfg.root().optional_child("input");
    return input ? input->real("voxel", 0.0, 0.0, 10.0) : 0.0;
  } catch (const config::ConfigError&) {
    return 0.0;
  }
}

int run_map_export(const MapExportOptions& o) {
  const char* name = "map export";
  const auto t_start = std::chrono::steady_clock::now();
  ElevationSettings settings;
  try {
    settings = load_elevation_settings(config_path(o.config, "elevation.yaml"));
  } catch (const config::ConfigError& e) {
    return fail(name, kExitUsage, e.what());
  }
  if (o.resolution && !(*o.resolution >= 0.02 && *o.resolution <= kMapExportMaxResolution))
    return fail(name, kExitUsage, "--resolution must be in [0.02, 2] m");
  if (!(o.margin >= 0 && o.margin <= 1000)) return fail(name, kExitUsage, "--margin must be in [0, 1000] m");
  if (!(o.max_range >= 0)) return fail(name, kExitUsage, "--max-range must be at least 0 m");
  if (!o.odometry.empty() && (o.odometry.rfind("can://", 0) == 0 || o.odometry.rfind("sim://", 0) == 0))
    return fail(name, kExitUsage, "--odometry reads a base log (candump://FILE or FILE), not a live bus");
  if (const std::string why = unwritable_any({o.out, o.png}); !why.empty()) return fail(name, kExitUsage, why);

  mapping::MapReader reader;
  if (const auto st = reader.open(o.map); !st) return fail(name, kExitUsage, with_path(o.map, st.error));
  if (reader.nodes().empty()) return fail(name, kExitUsage, o.map + ": the map has no node");
  const std::vector<Eigen::Vector2d> route = export_node_positions(reader);

  std::vector<Eigen::Vector2d> chain;
  if (!o.chain.empty()) {
    mapping::MapReader chain_reader;
    if (const auto st = chain_reader.open(o.chain); !st) return fail(name, kExitUsage, with_path(o.chain, st.error));
    chain = export_node_positions(chain_reader);
  }

  // The wheel odometry, put into the map frame: its pose at the first node's time is where
  // node 0's sensor pose puts the base (T_map_sensor * T_sensor_base), planar.
  std::vector<Eigen::Vector2d> odometry;
  nlohmann::json odometry_json;
  if (!o.odometry.empty()) {
    BaseSettings base;
    const auto protocol = reader.metadata().extra.find("base_protocol");
    try {
      base = load_base_settings(config_path("", base_config_for(protocol == reader.metadata().extra.end() ? "" : protocol->second).c_str()));
    } catch (const config::ConfigError& e) {
      return fail(name, kExitUsage, e.what());
    }
    drivers::CanOpenResult opened = open_base_bus(o.odometry, base, 0.0);
    if (!opened.bus) return fail(name, opened.bad_input ? kExitUsage : kExitRuntime, with_path(o.odometry, opened.error));
    OdomReplay replay(base);
    std::vector<loc::OdometrySample> samples;
    replay.on_odometry = [&](double t, const drivers::Pose2& p) { samples.push_back({t, p.x, p.y, p.yaw}); };
    if (!replay.run(*opened.bus)) return fail(name, replay.bad_log ? kExitUsage : kExitRuntime, o.odometry + ": " + replay.error);
    if (samples.empty()) return fail(name, kExitUsage, o.odometry + ": no odometry in the log");
    loc::OdometryTrack track(samples.size());  // interpolates between samples, holds at the ends
    for (const loc::OdometrySample& s : samples) track.push(s);
    const double t0 = reader.nodes().front().time_s;
    if (t0 < samples.front().t - 1.0 || t0 > samples.back().t + 1.0)
      warn(name, o.odometry + ": the odometry (" + std::to_string(samples.front().t) + " to " + std::to_string(samples.back().t) +
                     " s) does not cover the first node's time " + std::to_string(t0) + " s: aligned at its nearest end");
    const Eigen::Isometry3d T_base_sensor(reader.metadata().extrinsic);
    const Eigen::Isometry3d align = export_planar(reader.nodes().front().pose * T_base_sensor.inverse()) * track.pose(t0)->inverse();
    odometry.reserve(samples.size());
    for (const loc::OdometrySample& s : samples) odometry.push_back((align * Eigen::Vector3d(s.x, s.y, 0)).head<2>());
    // How far the wheels put the base at the last node's time from where the map puts it.
    const Eigen::Vector2d last_base = (reader.nodes().back().pose * T_base_sensor.inverse()).translation().head<2>();
    const double gap = ((align * *track.pose(reader.nodes().back().time_s)).translation().head<2>() - last_base).norm();
    odometry_json = {{"source", o.odometry}, {"samples", samples.size()}, {"first_s", samples.front().t},
                     {"last_s", samples.back().t}, {"aligned_at_s", t0}, {"last_node_gap_m", gap}};
  }

  // The grid: the nodes' bounding box and the margin, square, at the shipped resolution when
  // that fits in 4000 cells a side, else the coarsest needed (to the millimetre).
  Eigen::Vector2d lo = route.front(), hi = route.front();
  for (const auto& p : route) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  const Eigen::Vector2d box = hi - lo;
  const double needed_m = std::max(box.x(), box.y()) + 2 * o.margin;
  const auto cells_for = [&](double res) { return static_cast<double>(std::ceil(needed_m / res - 1e-9)) + 2; };  // +2: the snap
  double res = settings.map.resolution_m;
  std::string resolution_from = "config";
  std::string resolution_note;
  // Never finer than the local maps' own voxel (one point per voxel: finer cells leave empty
  // rows along a straight stretch, 8 of 65 nodes without a 0.1 m cell under them).
  if (const double voxel = local_map_voxel_m(reader.metadata()); !o.resolution && voxel > res) {
    res = voxel;
    resolution_from = "voxel";
  }
  if (o.resolution) {
    res = *o.resolution;
    resolution_from = "option";
    if (cells_for(res) > kMapExportMaxCells) {
      char buf[256];
      std::snprintf(buf, sizeof buf, "--resolution %g m gives %.0f cells a side for the route's %.1f m (at most %d): give %.3f m or coarser",
                    res, cells_for(res), needed_m, kMapExportMaxCells, std::ceil((needed_m / (kMapExportMaxCells - 2)) * 1000) / 1000);
      return fail(name, kExitUsage, buf);
    }
  } else if (cells_for(res) > kMapExportMaxCells) {
    const double coarse = std::ceil((needed_m / (kMapExportMaxCells - 2)) * 1000) / 1000;
    char buf[256];
    std::snprintf(buf, sizeof buf, "the configured %g m gives %.0f cells a side for the route's %.1f m (at most %d): coarsened to %.3f m",
                  res, cells_for(res), needed_m, kMapExportMaxCells, coarse);
    resolution_note = buf;
    if (coarse > kMapExportMaxResolution || cells_for(coarse) > kMapExportMaxCells)
      return fail(name, kExitUsage, with_path(o.map, "the route's box (" + std::to_string(needed_m) + " m) needs cells coarser than 2 m"));
    res = coarse;
    resolution_from = "coarsened";
  }
  const int n = static_cast<int>(cells_for(res));
  mapping::ElevationMapConfig mc = settings.map;
  mc.resolution_m = res;
  mc.size_m = n * res;
  // The local maps' points are in their node's sensor frame, already cut to the teach's range:
  // keep them all (elevation.yaml's min_range would drop the ground next to each node), or
  // those within --max-range of their node. The sensor model's variance grows with the range.
  mc.min_range_m = 0.0;
  mc.max_range_m = o.max_range > 0 ? o.max_range : 1e6;
  mc.max_touched_cells = static_cast<std::size_t>(n) * static_cast<std::size_t>(n);  // one classify() at the end
  mapping::ElevationMap map(mc);
  const Eigen::Vector2d centre = (lo + hi) / 2;
  map.move_to(centre);

  const auto t_build = std::chrono::steady_clock::now();
  mapping::MapNode node;
  mapping::InsertStats total;
  std::size_t points = 0;
  for (const mapping::NodeInfo& info : reader.nodes()) {
    if (const auto st = reader.load_node(info.id, node); !st) return fail(name, kExitUsage, with_path(o.map, st.error));
    const mapping::InsertStats st = map.insert(node.local_map.points(), info.pose);
    points += node.local_map.size();
    total.inserted += st.inserted;
    total.outside_grid += st.outside_grid;
    total.invalid += st.invalid;
    total.out_of_range += st.out_of_range;
  }
  const auto t_insert = std::chrono::steady_clock::now();
  map.classify();
  const auto t_classify = std::chrono::steady_clock::now();

  {
    std::ofstream csv(o.out);
    if (!csv) return fail(name, kExitRuntime, "cannot write " + o.out);
    write_cells_csv(map, csv);
    csv.close();
    if (!csv) return fail(name, kExitRuntime, "cannot write " + o.out);
  }
  ElevationPicture pic = draw_elevation(map, kMapExportMaxSidePx, true);
  draw_export_track(pic, chain, kChainColour);
  draw_export_track(pic, odometry, kOdometryColour);
  draw_export_track(pic, route, kMapNodesColour);
  {
    const auto [x, y] = pic.pixel(route.front());  // the start
    pic.image.circle(x, y, 4, {0, 0, 0}, false);
  }
  int ly = pic.legend_next_y + 10;
  pic.image.text(pic.legend_x, ly, "ROUTE", {0, 0, 0}, 1);
  ly += 16;
  export_legend_entry(pic, ly, kMapNodesColour, "map nodes (" + std::to_string(route.size()) + ")");
  if (!chain.empty()) export_legend_entry(pic, ly, kChainColour, "teach chain");
  if (!odometry.empty()) export_legend_entry(pic, ly, kOdometryColour, "wheel odometry");
  pic.image.circle(pic.legend_x + 5, ly + 5, 4, {0, 0, 0}, false);
  pic.image.text(pic.legend_x + 16, ly + 2, "start", {0, 0, 0}, 1);
  if (const std::string err = pic.image.write(o.png); !err.empty()) return fail(name, kExitRuntime, err);
  const auto t_end = std::chrono::steady_clock::now();

  const auto secs = [](auto a, auto b) { return std::chrono::duration<double>(b - a).count(); };
  const auto counts = map.class_counts();
  nlohmann::json classes;
  for (std::size_t k = 0; k < mapping::kPointClassCount; ++k) classes[std::string(mapping::kPointClassNames[k])] = counts[k];
  nlohmann::json j = {{"map", o.map},
                      {"nodes", reader.nodes().size()},
                      {"points", points},
                      {"inserted", total.inserted},
                      {"outside_grid", total.outside_grid},
                      {"out_of_range", total.out_of_range},
                      {"max_range_m", o.max_range > 0 ? nlohmann::json(o.max_range) : nlohmann::json(nullptr)},
                      {"invalid", total.invalid},
                      {"cells", map.observed_cells()},
                      {"cells_per_side", map.cells_per_side()},
                      {"resolution_m", res},
                      {"resolution_from", resolution_from},
                      {"size_m", map.cells_per_side() * res},
                      {"margin_m", o.margin},
                      {"route_box_m", {box.x(), box.y()}},
                      {"centre", {map.centre().x(), map.centre().y()}},
                      {"classes", classes},
                      {"footprint_bytes", map.footprint_bytes()},
                      {"png_cells_per_pixel", pic.cells_per_px},
                      {"insert_seconds", secs(t_build, t_insert)},
                      {"classify_seconds", secs(t_insert, t_classify)},
                      {"seconds", secs(t_start, t_end)},
                      {"out", o.out},
                      {"png", o.png}};
  if (!resolution_note.empty()) j["resolution_note"] = resolution_note;
  j["chain"] = o.chain.empty() ? nlohmann::json(nullptr) : nlohmann::json({{"map", o.chain}, {"nodes", chain.size()}});
  j["odometry"] = o.odometry.empty() ? nlohmann::json(nullptr) : odometry_json;
  if (!resolution_note.empty()) warn(name, resolution_note);
  if (o.json) {
    print_json(j);
  } else {
    std::printf("tnr map export: %zu nodes, %zu points into %zu cells (%d x %d at %g m, %.1f m a side) in %.2f s -> %s, %s\n",
                reader.nodes().size(), points, map.observed_cells(), map.cells_per_side(), map.cells_per_side(), res,
                map.cells_per_side() * res, secs(t_start, t_end), o.out.c_str(), o.png.c_str());
    for (std::size_t k = 0; k < mapping::kPointClassCount; ++k)
      std::printf("  %s: %zu\n", std::string(mapping::kPointClassNames[k]).c_str(), counts[k]);
  }
  return kExitOk;
}

}  // namespace

void add_map_command(CLI::App& root, CommandList& commands) {
  CLI::App* map = root.add_subcommand("map", "Whole-map products of a taught map: export");
  map->require_subcommand(1);
  auto o = std::make_shared<MapExportOptions>();
  CLI::App* app = map->add_subcommand("export", "The global elevation map of a taught route: cells CSV and PNG (issue #16)");
  app->add_option("map", o->map, "The map (*.tnrmap): a teach, prune or loopclose output")->required();
  app->add_option("--out", o->out, "GRID.csv: one row per observed cell (the columns of tnr elevation)")->required();
  app->add_option("--png", o->png, "MAP.png: the classes by colour, the trajectories, legend and scale bar")->required();
  app->add_option("--chain", o->chain, "The teach pass's dense map, its node positions drawn grey (the ICP chain)");
  app->add_option("--odometry", o->odometry, "The teach pass's base log (candump://FILE or FILE), drawn blue");
  app->add_option("--resolution", o->resolution,
                  "Cell side in metres (default: elevation.yaml's, coarsened when the route needs more than 4000 cells)");
  app->add_option("--margin", o->margin, "Metres of grid around the nodes' bounding box")->capture_default_str();
  app->add_option("--max-range", o->max_range, "Use only the points within this many metres of their node (0: all)")
      ->capture_default_str();
  app->add_option("--config", o->config, "Elevation settings YAML (default: config/elevation.yaml)");
  app->add_flag("--json", o->json, "Print one JSON summary on stdout");
  commands.push_back({app, [o] {
    try {
      return run_map_export(*o);
    } catch (const std::exception& e) {  // the grid's allocation, a node's decoding
      return fail("map export", kExitRuntime, e.what());
    }
  }});
}

}  // namespace tnr::tools
