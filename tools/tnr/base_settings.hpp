#pragma once
// Wiring: config/husky_a300.yaml / husky_a200.yaml -> the base driver's settings.
#include <array>
#include <filesystem>
#include <string>

#include "tnr/drivers/base_driver.hpp"

namespace tnr::tools {

struct BaseSettings {
  std::filesystem::path file;
  std::string bus;  // the default bus URI
  std::array<double, 6> lidar_extrinsic = {0.05, 0.0, 0.62, 0.0, 0.0, 0.0};  // x y z roll pitch yaw
  drivers::BaseDriverConfig driver;
};

// Throws config::ConfigError naming the file and key on any invalid entry.
BaseSettings load_base_settings(const std::filesystem::path& file);

// The shipped file for a protocol name: "lynx" -> husky_a300.yaml, "puma" -> husky_a200.yaml.
std::string base_config_for(const std::string& protocol);

}  // namespace tnr::tools
