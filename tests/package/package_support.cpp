#include "package_support.hpp"

#include <cstdlib>
#include <utility>

#include "test_support.hpp"

namespace tnr::test {

bool have_program(const std::string& name) { return run_shell("command -v " + shell_quote(name)).exit_code == 0; }

ScopedEnv::ScopedEnv(std::string name, const std::optional<std::string>& value) : name_(std::move(name)) {
  if (const char* v = std::getenv(name_.c_str())) old_ = v;
  if (value)
    ::setenv(name_.c_str(), value->c_str(), 1);
  else
    ::unsetenv(name_.c_str());
}

ScopedEnv::~ScopedEnv() {
  if (old_)
    ::setenv(name_.c_str(), old_->c_str(), 1);
  else
    ::unsetenv(name_.c_str());
}

BuiltDeb build_deb(const std::filesystem::path& out_dir) {
  const auto r = run_shell(shell_quote(TNR_CPACK_COMMAND) + " -G DEB --config " +
                           shell_quote(std::string(TNR_BUILD_DIR) + "/CPackConfig.cmake") + " -B " + shell_quote(out_dir.string()));
  if (r.exit_code != 0) return {{}, "cpack failed (" + std::to_string(r.exit_code) + "):\n" + r.out + r.err};
  return find_deb(out_dir);
}

BuiltDeb find_deb(const std::filesystem::path& dir) {
  BuiltDeb b;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec))
    if (e.path().extension() == ".deb") {
      if (!b.file.empty()) return {{}, "more than one .deb in " + dir.string()};
      b.file = e.path();
    }
  if (b.file.empty()) b.error = "no .deb in " + dir.string() + (ec ? ": " + ec.message() : std::string());
  return b;
}

BuiltDeb package_for_tests(const std::filesystem::path& scratch) {
  if (const char* dir = std::getenv("TNR_TEST_DEB_DIR"); dir != nullptr && *dir != '\0') {
    BuiltDeb b = find_deb(dir);
    if (!b.error.empty()) b.error = "ctest's Package.Build made no package: " + b.error;
    return b;
  }
  return build_deb(scratch);
}

}  // namespace tnr::test
