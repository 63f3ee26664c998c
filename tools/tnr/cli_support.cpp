#include "tnr/cli_support.hpp"

#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>

#include <iostream>

#include "tnr/config_dir.hpp"

namespace tnr::tools {

int fail(std::string_view command, int code, std::string_view reason) {
  std::cerr << "tnr " << command << ": " << reason << '\n';
  return code;
}

void warn(std::string_view command, std::string_view message) {
  std::cerr << "tnr " << command << ": warning: " << message << '\n';
}

std::string with_path(const std::string& path, const std::string& error) {
  return error.find(path) != std::string::npos ? error : path + ": " + error;
}

void print_json(const nlohmann::json& j, int indent) {
  std::cout << j.dump(indent, ' ', false, nlohmann::json::error_handler_t::replace) << '\n';
}

std::string non_finite_option(CLI::App& app) {
  for (const CLI::Option* opt : app.get_options()) {
    if (opt->count() == 0) continue;
    for (const std::string& value : opt->results()) {
      // A count given as negative: CLI11 wraps "-1" into an unsigned option (2^64 - 1).
      if (opt->get_type_name() == "UINT" && value.find('-') != std::string::npos)
        return opt->get_name() + ": a count, not negative: \"" + value + "\"";
      std::size_t b = 0;
      while (b <= value.size()) {  // each comma-separated field: --origin x,y,z
        const std::size_t e = std::min(value.find(',', b), value.size());
        const std::string field = value.substr(b, e - b);
        char* end = nullptr;
        const double v = std::strtod(field.c_str(), &end);
        if (!field.empty() && end == field.c_str() + field.size() && !std::isfinite(v))
          return opt->get_name() + ": not a finite number: \"" + value + "\" (every number must be finite)";
        b = e + 1;
      }
    }
  }
  for (CLI::App* sub : app.get_subcommands(nullptr))
    if (sub->parsed())
      if (std::string bad = non_finite_option(*sub); !bad.empty()) return bad;
  return {};
}

std::string unwritable(const std::string& file) {
  if (file.empty()) return {};
  const std::filesystem::path p(file);
  std::error_code ec;
  if (std::filesystem::is_directory(p, ec)) return file + ": is a folder, not a file";
  const std::filesystem::path dir = p.has_parent_path() ? p.parent_path() : std::filesystem::path(".");
  if (!std::filesystem::is_directory(dir, ec)) return file + ": no folder " + dir.string();
  std::string probe = (dir / ".tnr-probe-XXXXXX").string();
  const int fd = ::mkstemp(probe.data());
  if (fd < 0) return file + ": cannot write in " + dir.string() + ": " + std::strerror(errno);
  ::close(fd);
  ::unlink(probe.c_str());
  return {};
}

std::string unwritable_any(std::initializer_list<std::string> files) {
  for (const std::string& f : files)
    if (std::string why = unwritable(f); !why.empty()) return why;
  return {};
}

std::string readable_range_message(const std::string& message) {
  static const std::string kRange = " not in range ";
  const std::size_t at = message.find(kRange);
  if (at == std::string::npos) return message;
  const std::size_t lo_begin = at + kRange.size();
  const std::size_t to = message.find(" to ", lo_begin);
  if (to == std::string::npos) return message;
  std::size_t hi_end = to + 4;
  while (hi_end < message.size() && message[hi_end] != ' ') ++hi_end;
  char* end = nullptr;
  const std::string lo_text = message.substr(lo_begin, to - lo_begin), hi_text = message.substr(to + 4, hi_end - to - 4);
  const double lo = std::strtod(lo_text.c_str(), &end);
  if (end != lo_text.c_str() + lo_text.size()) return message;
  const double hi = std::strtod(hi_text.c_str(), &end);
  if (end != hi_text.c_str() + hi_text.size()) return message;
  char limits[96];
  if (hi >= 1e300) std::snprintf(limits, sizeof limits, ": at least %g", lo);
  else if (lo <= -1e300) std::snprintf(limits, sizeof limits, ": at most %g", hi);
  else std::snprintf(limits, sizeof limits, " %g to %g", lo, hi);
  return message.substr(0, at) + " not in range" + limits + message.substr(hi_end);
}

std::string command_name(const CLI::App& app) {
  std::string name = app.get_name();
  for (const CLI::App* p = app.get_parent(); p && p->get_parent(); p = p->get_parent()) name = p->get_name() + " " + name;
  return name;
}

std::string default_config_dir() { return find_config_dir().string(); }

std::string config_path(const std::string& option, const char* name) {
  return option.empty() ? default_config_dir() + "/" + name : option;
}

}  // namespace tnr::tools
