// libFuzzer target for the YAML config loaders (config/src/config_file.cpp and the wiring in
// tools/tnr/*_settings.cpp): the first byte picks the loader (hdl32e, icp, elevation, base,
// teach_repeat, the ros-drivers YAML and VeloView XML calibrations, or ConfigFile::parse in
// memory), the rest is the file, written to /tmp/tnr_fuzz_config_<pid>/ (removed at exit) beside
// copies of the shipped icp.yaml, elevation.yaml and hdl32e_calibration.yaml: teach_repeat.yaml
// names the first two relative to its folder, hdl32e.yaml falls back to the third. Refusing the
// file with config::ConfigError is the loaders' contract; any other exception escaping, a crash,
// an out-of-bounds access or UB (ASan/UBSan) or a hang is a failure.
//   ./fuzz_config_files -max_len=8192 -dict=fuzz_config_files.dict corpus/
//   (seeds: tests/fuzz/corpus/fuzz_config_files)
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <string_view>
#include <system_error>

#include "tnr/base_settings.hpp"
#include "tnr/config/config_file.hpp"
#include "tnr/elevation_settings.hpp"
#include "tnr/icp_settings.hpp"
#include "tnr/lidar_settings.hpp"
#include "tnr/teach_repeat_settings.hpp"

#include "fuzz_input_file.hpp"

namespace {

namespace fs = std::filesystem;

const fs::path& work_dir() {
  static const fs::path dir = [] {
    const fs::path d = fs::temp_directory_path() / ("tnr_fuzz_config_" + std::to_string(::getpid()));
    fs::create_directories(d);
    for (const char* name : {"icp.yaml", "elevation.yaml", "hdl32e_calibration.yaml"})
      fs::copy_file(fs::path(TNR_CONFIG_DIR) / name, d / name, fs::copy_options::overwrite_existing);
    return d;
  }();
  // Registered once `dir` is built, so it runs at exit before `dir` is destroyed.
  static const bool cleanup = std::atexit([] {
    std::error_code ec;
    fs::remove_all(work_dir(), ec);
  }) == 0;
  (void)cleanup;
  return dir;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace tnr::tools;
  if (size == 0) return 0;
  const unsigned pick = data[0] % 8u;
  const fs::path file = work_dir() / (pick == 6 ? "fuzzed.xml" : "fuzzed.yaml");
  if (pick != 7 && !tnr::fuzz::write_input(file.c_str(), data + 1, size - 1)) std::abort();  // the harness itself failed
  try {
    switch (pick) {
      case 0: {
        const LidarSettings s = load_lidar_settings(file, work_dir());
        if (!(s.decoder.max_range_m > s.decoder.min_range_m)) std::abort();
        break;
      }
      case 1: load_icp_settings(file); break;
      case 2: load_elevation_settings(file); break;
      case 3: load_base_settings(file); break;
      case 4: load_teach_repeat_settings(file); break;
      case 5:
      case 6: load_calibration(file); break;
      default: {
        const std::string_view text(reinterpret_cast<const char*>(data) + 1, size - 1);
        tnr::config::ConfigFile::parse(text, "fuzzed.yaml").root().finish();
        break;
      }
    }
  } catch (const tnr::config::ConfigError& e) {
    if (std::string_view(e.what()).empty()) std::abort();  // refused, with a reason: fine
  }
  return 0;
}
