#pragma once
// Wiring: config/icp.yaml (validated by tnr::config) -> the ICP's and LOCALISES' settings.
// One file shared by teach, repeat and prune, so the pruner localises exactly as the robot does.
#include <filesystem>
#include <string>

#include "tnr/localisation/icp_config.hpp"
#include "tnr/localisation/localises.hpp"

namespace tnr::tools {

struct IcpSettings {
  std::filesystem::path file;  // the YAML this came from
  std::string preset;          // "custom" or "seed000" (the keys then override the preset)
  double voxel_m = 0.25;       // input voxel-grid downsampling (0: off)
  loc::IcpConfig icp;
  loc::LocalisesConfig localises;
};

// Throws config::ConfigError naming the file and key on any invalid entry.
IcpSettings load_icp_settings(const std::filesystem::path& file);

}  // namespace tnr::tools
