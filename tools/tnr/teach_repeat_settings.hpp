#pragma once
// Wiring: config/teach_repeat.yaml (+ the icp.yaml and elevation.yaml it names) -> the
// settings of teach, repeat and the local maps they share.
#include <filesystem>
#include <string>

#include "runtime/drive_config.hpp"
#include "tnr/icp_settings.hpp"
#include "tnr/localisation/local_map_builder.hpp"
#include "tnr/localisation/repeat_localiser.hpp"
#include "tnr/localisation/teach_mapper.hpp"
#include "tnr/mapping/elevation_map.hpp"

namespace tnr::tools {

// The envelope (seed 001, docs/envelope.md): what `tnr envelope predict` uses by default and
// how repeat keeps inside a map's corridors.
struct EnvelopeSettings {
  std::filesystem::path model_file;  // the default model (config/envelope_model.json)
  double level = 0.9;                // a corridor's edge: P(localises) falls below this
  double max_offset_m = 1.0;         // predicted from -this to +this ...
  double offset_step_m = 0.05;       // ... in these steps
  double tracker_margin_m = 0.1;     // the tracker's offset kept this far inside a node's corridor
  double min_corridor_m = 0.25;      // the off-path rule never nearer the path than this (either side)
};

struct TeachRepeatSettings {
  std::filesystem::path file, icp_file, elevation_file;
  IcpSettings icp;
  mapping::ElevationMapConfig elevation;
  loc::LocalMapConfig local_map;
  loc::TeachConfig teach;
  loc::RepeatConfig repeat;
  runtime::DriveConfig drive;  // `tnr repeat --drive`
  EnvelopeSettings envelope;
  std::size_t odometry_buffer = 4096;
  // The three files' text, recorded in a taught map's metadata.
  std::string text, icp_text, elevation_text;
};

// Throws config::ConfigError naming the file and key on any invalid entry.
TeachRepeatSettings load_teach_repeat_settings(const std::filesystem::path& file);

}  // namespace tnr::tools
