#include "tnr/cli_support.hpp"

#include <cstdlib>
#include <iostream>

namespace tnr::tools {

int fail(std::string_view command, int code, std::string_view reason) {
  std::cerr << "tnr " << command << ": " << reason << '\n';
  return code;
}

std::string default_config_dir() {
  if (const char* env = std::getenv("TNR_CONFIG_DIR"); env != nullptr && *env != '\0') return env;
  return TNR_CONFIG_DIR;
}

std::string config_path(const std::string& option, const char* name) {
  return option.empty() ? default_config_dir() + "/" + name : option;
}

}  // namespace tnr::tools
