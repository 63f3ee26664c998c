#pragma once
// Wiring: config/hdl32e.yaml (validated by tnr::config) -> the drivers' settings structs.
// Lives with the tools because drivers may not depend on config (design card).
#include <filesystem>
#include <string>

#include "tnr/drivers/hdl32e_calibration.hpp"
#include "tnr/drivers/hdl32e_decoder.hpp"
#include "tnr/drivers/lidar_source.hpp"
#include "tnr/drivers/scan_assembler.hpp"

namespace tnr::tools {

struct LidarSettings {
  std::filesystem::path file;              // the YAML this came from
  std::filesystem::path calibration_file;  // the calibration it names
  std::string default_source;              // sensor.source
  double silence_timeout_s = 0.2;
  drivers::SourceOptions source;
  drivers::DecoderSettings decoder;
  drivers::AssemblerSettings assembler;
};

// Throws config::ConfigError naming the file and key on any invalid entry. Without a
// `calibration` key, the shipped calibration in `shipped_dir` is used.
LidarSettings load_lidar_settings(const std::filesystem::path& file, const std::filesystem::path& shipped_dir);

// A calibration in the ros-drivers YAML format (*.yaml, *.yml) or VeloView's XML (*.xml).
drivers::Hdl32eCalibration load_calibration(const std::filesystem::path& file);

}  // namespace tnr::tools
