#pragma once
// Wiring: config/elevation.yaml (validated by tnr::config) -> the elevation mapper's config.
#include <cstdint>
#include <filesystem>

#include "tnr/config/config_file.hpp"
#include "tnr/mapping/elevation_map.hpp"

namespace tnr::tools {

struct ElevationSettings {
  std::filesystem::path file;        // the YAML this came from
  mapping::ElevationMapConfig map;   // grid, sensor model, class thresholds, features
  std::uint64_t feature_seed = 1;    // features.seed: the random subset ICP gets
};

// Throws config::ConfigError naming the file and key on any invalid entry (unknown keys too).
ElevationSettings load_elevation_settings(const std::filesystem::path& file);

// The same keys read from a section of another file (e.g. an `elevation:` block of a teach or
// repeat config). Calls finish() on `s`.
ElevationSettings read_elevation_settings(config::Section& s);

}  // namespace tnr::tools
