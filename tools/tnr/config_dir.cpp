#include "tnr/config_dir.hpp"

#include <cstdlib>
#include <system_error>

namespace tnr::tools {

ConfigSearch installed_config_search() { return {TNR_SYSTEM_CONFIG_DIR, TNR_CONFIG_DIR}; }

std::filesystem::path find_config_dir(const ConfigSearch& search) {
  if (const char* env = std::getenv("TNR_CONFIG_DIR"); env != nullptr && *env != '\0') return env;
  std::error_code ec;  // an unreadable /etc/tnr counts as absent, like a missing one
  if (!search.system_dir.empty() && std::filesystem::is_regular_file(search.system_dir / kConfigMarker, ec))
    return search.system_dir;
  return search.build_dir;
}

std::filesystem::path find_config_dir() { return find_config_dir(installed_config_search()); }

}  // namespace tnr::tools
