#include "tnr/elevation_settings.hpp"

#include <cmath>
#include <string>

namespace tnr::tools {

ElevationSettings read_elevation_settings(config::Section& root) {
  ElevationSettings out;
  mapping::ElevationMapConfig& c = out.map;
  const mapping::ElevationMapConfig d;  // the defaults, one place (elevation_map.hpp)
  if (auto g = root.optional_child("grid")) {
    c.resolution_m = g->real("resolution", d.resolution_m, 0.02, 2.0);
    c.size_m = g->real("size", d.size_m, 1.0, 400.0);
    if (c.size_m / c.resolution_m > 4000.0)
      g->error("size", "at most 4000 cells per side (size / resolution), got " +
                           std::to_string(static_cast<long>(std::lround(c.size_m / c.resolution_m))));
    if (c.size_m < 4 * c.resolution_m) g->error("size", "expected at least 4 cells (4 x grid.resolution)");
    c.max_touched_cells = static_cast<std::size_t>(g->integer("max_touched_cells",
        static_cast<std::int64_t>(d.max_touched_cells), 1000, 16000000));
    g->finish();
  }
  if (auto s = root.optional_child("sensor_model")) {
    c.variance_base_m2 = s->real("variance_base", d.variance_base_m2, 1e-8, 1.0);
    c.variance_per_m_m2 = s->real("variance_per_m", d.variance_per_m_m2, 0.0, 1.0);
    c.min_range_m = s->real("min_range", d.min_range_m, 0.0, 100.0);
    c.max_range_m = s->real("max_range", d.max_range_m, 0.1, 200.0);
    if (c.max_range_m <= c.min_range_m) s->error("max_range", "must be greater than sensor_model.min_range");
    s->finish();
  }
  if (auto k = root.optional_child("classes")) {
    c.vertical_variance_m2 = k->real("vertical_variance", d.vertical_variance_m2, 1e-6, 10.0);
    c.interval_join_m = k->real("interval_join", d.interval_join_m, 0.0, 2.0);
    c.robot_height_m = k->real("robot_height", d.robot_height_m, 0.05, 10.0);
    c.traversable_normal_deg = k->real("traversable_normal_deg", d.traversable_normal_deg, 45.0, 90.0);
    c.edge_height_m = k->real("edge_height", d.edge_height_m, 0.01, 5.0);
    c.plane_fit_radius_cells = static_cast<int>(k->integer("plane_fit_radius_cells", d.plane_fit_radius_cells, 1, 5));
    c.min_points_per_cell = static_cast<int>(k->integer("min_points_per_cell", d.min_points_per_cell, 1, 1000));
    c.max_intervals = static_cast<int>(k->integer("max_intervals", d.max_intervals, 2, 16));
    k->finish();
  }
  if (auto f = root.optional_child("features")) {
    c.features_per_class = static_cast<int>(f->integer("per_class", d.features_per_class, 0, 100000));
    out.feature_seed = static_cast<std::uint64_t>(f->integer("seed", 1, 0, INT64_MAX));
    f->finish();
  }
  root.finish();
  return out;
}

ElevationSettings load_elevation_settings(const std::filesystem::path& file) {
  auto cfg = config::ConfigFile::load(file);
  ElevationSettings s = read_elevation_settings(cfg.root());
  s.file = file;
  return s;
}

}  // namespace tnr::tools
