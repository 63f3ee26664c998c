#include "tnr/teach_repeat_settings.hpp"

#include <cmath>
#include <fstream>
#include <sstream>

#include "tnr/config/config_file.hpp"
#include "tnr/elevation_settings.hpp"

namespace tnr::tools {
namespace {

std::string slurp(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

constexpr double kDeg = M_PI / 180.0;

void load_drive_settings(config::Section& d, runtime::DriveConfig& c) {
  c.control_hz = d.real("control_hz", 50.0, 10.0, 500.0);
  c.acquire_timeout_s = d.real("acquire_timeout_s", 15.0, 0.5, 3600.0);
  c.give_up_after_s = d.real("give_up_after_s", 60.0, 0.5, 86400.0);
  if (auto t = d.optional_child("tracker")) {
    runtime::TrackerConfig& k = c.tracker;
    k.max_speed_m_s = t->real("max_speed", 1.0, 0.05, 2.0);
    k.min_speed_m_s = t->real("min_speed", 0.2, 0.0, 2.0);
    k.max_lateral_accel_m_s2 = t->real("max_lateral_accel", 0.6, 0.05, 5.0);
    k.decel_m_s2 = t->real("decel", 0.5, 0.05, 5.0);
    k.end_tolerance_m = t->real("end_tolerance", 0.15, 0.01, 5.0);
    k.gain_lateral_per_m2 = t->real("gain_lateral", 4.0, 0.0, 100.0);
    k.gain_heading_per_m = t->real("gain_heading", 4.0, 0.0, 100.0);
    k.direction_window_m = t->real("direction_window", 0.6, 0.05, 10.0);
    t->finish();
  }
  if (auto f = d.optional_child("safety")) {
    runtime::SafetyConfig& k = c.safety;
    k.lidar_silent_s = f->real("lidar_silent_s", 0.2, 0.01, 10.0);
    k.resume_after_s = f->real("resume_after_s", 1.0, 0.0, 600.0);
    k.off_path_m = f->real("off_path", 0.0, 0.0, 100.0);
    k.obstacle_margin_m = f->real("obstacle_margin", 0.5, 0.0, 10.0);
    k.corridor_half_width_m = f->real("corridor_half_width", 0.34, 0.05, 10.0);
    k.obstacle_min_points = static_cast<int>(f->integer("obstacle_min_points", 8, 1, 100000));
    k.front_m = f->real("front", 0.5, 0.0, 10.0);
    k.obstacle_horizon_m = f->real("obstacle_horizon", 4.0, 0.5, 50.0);
    k.obstacle_min_height_m = f->real("obstacle_min_height", 0.15, 0.02, 2.0);
    k.ground_radius_m = f->real("ground_radius", 0.3, 0.0, 2.0);
    k.max_ground_slope_deg = f->real("max_ground_slope_deg", 15.0, 0.0, 45.0);
    k.reaction_s = f->real("reaction_s", 0.15, 0.0, 10.0);
    f->finish();
  }
  d.finish();
}

}  // namespace

TeachRepeatSettings load_teach_repeat_settings(const std::filesystem::path& file) {
  auto cfg = config::ConfigFile::load(file);
  config::Section& root = cfg.root();
  TeachRepeatSettings s;
  s.file = file;
  s.icp_file = root.path_to("icp", "icp.yaml");
  s.elevation_file = root.path_to("elevation", "elevation.yaml");
  if (auto m = root.optional_child("local_map")) {
    s.local_map.classify = m->flag("classify", true);
    s.local_map.max_range_m = m->real("max_range", 60.0, 1.0, 200.0);
    s.local_map.max_points = static_cast<std::size_t>(m->integer("max_points", 40000, 100, 500000));
    m->finish();
  }
  if (auto t = root.optional_child("teach")) {
    loc::TeachConfig& c = s.teach;
    c.node_spacing_m = t->real("node_spacing", 0.2, 0.01, 100.0);
    c.node_angle_rad = t->real("node_angle_deg", 5.0, 0.1, 180.0) * kDeg;
    c.icp_odometry = t->flag("icp_odometry", true);
    c.max_prior_jump_m = t->real("max_prior_jump", 0.5, 0.0, 100.0);
    c.max_prior_jump_rad = t->real("max_prior_jump_deg", 11.5, 0.0, 180.0) * kDeg;
    c.min_inlier_ratio = t->real("min_inlier_ratio", 0.3, 0.0, 1.0);
    s.odometry_buffer = static_cast<std::size_t>(t->integer("odometry_buffer", 4096, 16, 1 << 22));
    if (auto g = t->optional_child("gravity")) {
      c.gravity.gain = g->real("gain", c.gravity.gain, 0.0, 1.0);
      c.gravity.max_force_error = g->real("max_force_error", c.gravity.max_force_error, 0.0, 1.0);
      c.gravity.max_turn_rate_rad_s = g->real("max_turn_rate_deg_s", c.gravity.max_turn_rate_rad_s / kDeg, 0.0, 360.0) * kDeg;
      c.gravity.max_speed_change_m_s2 = g->real("max_speed_change", c.gravity.max_speed_change_m_s2, 0.0, 100.0);
      g->finish();
    }
    t->finish();
  }
  if (auto r = root.optional_child("repeat")) {
    loc::RepeatConfig& c = s.repeat;
    c.min_inlier_ratio = r->real("min_inlier_ratio", 0.8, 0.0, 1.0);
    c.max_residual_m = r->real("max_residual", 0.25, 0.0, 10.0);
    c.max_jump_m = r->real("max_jump", 0.3, 0.0, 100.0);
    c.max_jump_rad = r->real("max_jump_deg", 5.7, 0.0, 180.0) * kDeg;
    c.max_jump_tilt_rad = r->real("max_jump_tilt_deg", 20.0, 0.0, 180.0) * kDeg;
    c.lost_after_s = r->real("lost_after_s", 0.5, 0.0, 60.0);
    c.reacquire_scans = static_cast<int>(r->integer("reacquire_scans", 3, 1, 1000));
    c.acquire_x_m = r->real("acquire_x", 1.5, 0.01, 100.0);
    c.acquire_y_m = r->real("acquire_y", 0.75, 0.01, 100.0);
    c.acquire_theta_rad = r->real("acquire_theta_deg", 10.3, 0.1, 180.0) * kDeg;
    r->finish();
  }
  if (auto d = root.optional_child("drive")) load_drive_settings(*d, s.drive);
  s.envelope.model_file = root.path_to("envelope_model", "envelope_model.json");
  if (auto e = root.optional_child("envelope")) {
    s.envelope.level = e->real("level", 0.9, 0.5, 0.999);
    s.envelope.max_offset_m = e->real("max_offset", 1.0, 0.05, 10.0);
    s.envelope.offset_step_m = e->real("offset_step", 0.05, 0.005, 1.0);
    s.envelope.tracker_margin_m = e->real("tracker_margin", 0.1, 0.0, 1.0);
    s.envelope.min_corridor_m = e->real("min_corridor", 0.25, 0.0, 10.0);
    e->finish();
  }
  root.finish();
  s.icp = load_icp_settings(s.icp_file);
  const ElevationSettings e = load_elevation_settings(s.elevation_file);
  s.elevation = e.map;
  // One voxel for everything ICP sees: `tnr icp`'s input grid is the local maps' grid.
  s.local_map.voxel_m = s.icp.voxel_m > 0 ? s.icp.voxel_m : s.local_map.voxel_m;
  s.text = slurp(file);
  s.icp_text = slurp(s.icp_file);
  s.elevation_text = slurp(s.elevation_file);
  return s;
}

}  // namespace tnr::tools
