#include "tnr/base_settings.hpp"

#include <algorithm>

#include "tnr/config/config_file.hpp"

namespace tnr::tools {

std::string base_config_for(const std::string& protocol) {
  return protocol == "puma" ? "husky_a200.yaml" : "husky_a300.yaml";
}

BaseSettings load_base_settings(const std::filesystem::path& file) {
  auto cfg = config::ConfigFile::load(file);
  config::Section& root = cfg.root();
  BaseSettings s;
  s.file = file;
  drivers::BaseDriverConfig& d = s.driver;
  d.protocol = root.choice("protocol", "lynx", {"lynx", "puma"}) == "lynx" ? fw::BaseProtocol::Lynx
                                                                           : fw::BaseProtocol::Puma;
  const bool puma = d.protocol == fw::BaseProtocol::Puma;
  if (puma) {  // A200 defaults
    d.geometry = {0.1651, 0.555, 1.875};
    d.limits = {1.0, 3.0, 2.0, 6.0};
    d.nodes = {2, 3, 4, 5};
  }
  s.bus = root.text("bus", puma ? "can://can0" : "can://vcan0");
  if (root.has("lidar_extrinsic")) {
    const auto v = root.real_list("lidar_extrinsic", 6, -10.0, 10.0);
    std::copy(v.begin(), v.end(), s.lidar_extrinsic.begin());
  }
  if (auto g = root.optional_child("geometry")) {
    d.geometry.wheel_radius_m = g->real("wheel_radius", d.geometry.wheel_radius_m, 0.01, 2.0);
    d.geometry.track_m = g->real("track", d.geometry.track_m, 0.05, 5.0);
    d.geometry.track_multiplier = g->real("track_multiplier", d.geometry.track_multiplier, 0.5, 5.0);
    g->finish();
  }
  if (auto l = root.optional_child("limits")) {
    d.limits.max_v_m_s = l->real("max_v", d.limits.max_v_m_s, 0.0, 5.0);
    d.limits.max_a_m_s2 = l->real("max_a", d.limits.max_a_m_s2, 0.01, 20.0);
    d.limits.max_w_rad_s = l->real("max_w", d.limits.max_w_rad_s, 0.0, 10.0);
    d.limits.max_alpha_rad_s2 = l->real("max_alpha", d.limits.max_alpha_rad_s2, 0.01, 50.0);
    l->finish();
  }
  if (root.has("nodes")) {
    const auto ids = root.integer_list("nodes", 4, 1, puma ? 63 : 127);
    for (std::size_t i = 0; i < 4; ++i) d.nodes[i] = static_cast<std::uint8_t>(ids[i]);
    for (std::size_t i = 0; i < 4; ++i)
      for (std::size_t k = i + 1; k < 4; ++k)
        if (ids[i] == ids[k])
          root.error("nodes", "each wheel needs its own controller id (" + std::to_string(ids[i]) + " is given twice)");
  }
  if (root.has("directions")) {
    const auto dirs = root.integer_list("directions", 4, -1, 1);
    for (std::size_t i = 0; i < 4; ++i) {
      if (dirs[i] == 0) root.error("directions", "each entry must be 1 or -1");
      d.directions[i] = static_cast<int>(dirs[i]);
    }
  }
  if (auto p = root.optional_child("puma")) {
    d.gear_ratio = p->real("gear_ratio", d.gear_ratio, 1.0, 1000.0);
    d.puma_startup.encoder_lines =
        static_cast<std::uint16_t>(p->integer("encoder_lines", d.puma_startup.encoder_lines, 1, 65535));
    p->finish();
  }
  if (auto c = root.optional_child("control")) {
    d.demand_hz = c->real("demand_hz", d.demand_hz, 5.0, 500.0);
    d.command_timeout_s = c->real("command_timeout", d.command_timeout_s, 0.02, 5.0);
    d.feedback_timeout_s = c->real("feedback_timeout", d.feedback_timeout_s, 0.02, 5.0);
    d.protection_period_s = c->real("protection_period", d.protection_period_s, 0.1, 10.0);
    c->finish();
  }
  if (auto o = root.optional_child("odometry")) {
    d.odometry_source = o->choice("source", "travel", {"travel", "velocity"}) == "travel"
                            ? drivers::BaseDriverConfig::OdometrySource::Travel
                            : drivers::BaseDriverConfig::OdometrySource::Velocity;
    d.noise.k_per_metre = o->real("noise_per_metre", d.noise.k_per_metre, 0.0, 1.0);
    o->finish();
  }
  root.finish();
  return s;
}

}  // namespace tnr::tools
