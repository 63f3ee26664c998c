#include "tnr/cli_support.hpp"

#include <iostream>

#include "tnr/config_dir.hpp"

namespace tnr::tools {

int fail(std::string_view command, int code, std::string_view reason) {
  std::cerr << "tnr " << command << ": " << reason << '\n';
  return code;
}

std::string default_config_dir() { return find_config_dir().string(); }

std::string config_path(const std::string& option, const char* name) {
  return option.empty() ? default_config_dir() + "/" + name : option;
}

}  // namespace tnr::tools
