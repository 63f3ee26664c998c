#pragma once
// Where tnr finds its shipped configuration when no --config names a file (docs/deploy.md):
//   1. $TNR_CONFIG_DIR, taken as given: it is an explicit choice, so a file missing there is an
//      error that names it, never a silent fall-back to another folder;
//   2. /etc/tnr (the installed package's conffiles), but only when it holds hdl32e.yaml, so a
//      half-present /etc/tnr (say, only tnr.env) does not win over a complete folder;
//   3. the build tree's config/ (the source folder compiled in), the last fallback.
// One folder serves every file of a run: taking /etc/tnr's icp.yaml with the source tree's
// hdl32e.yaml would make a run's configuration depend on which files happen to be missing.
// The simulator's worlds are the `worlds/` folder of the same directory.
#include <filesystem>

namespace tnr::tools {

// The file whose presence makes a candidate folder count (every command needs it or its
// calibration, and the package always ships it).
inline constexpr const char* kConfigMarker = "hdl32e.yaml";

// The folders tried after $TNR_CONFIG_DIR, in order.
struct ConfigSearch {
  std::filesystem::path system_dir;  // the installed configuration (/etc/tnr)
  std::filesystem::path build_dir;   // the source tree's config/, used when nothing else counts
};

// The compiled-in pair: TNR_SYSTEM_CONFIG_DIR and TNR_CONFIG_DIR (CMakeLists.txt).
ConfigSearch installed_config_search();

// The rule above for `search`; reads $TNR_CONFIG_DIR (empty counts as unset).
std::filesystem::path find_config_dir(const ConfigSearch& search);

// The rule above for the compiled-in folders: what every command uses.
std::filesystem::path find_config_dir();

}  // namespace tnr::tools
