#include "package_support.hpp"

#include <cstdlib>
#include <utility>

#include "test_support.hpp"

namespace tnr::test {

std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (const char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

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
  BuiltDeb b;
  const auto r = run_shell(shell_quote(TNR_CPACK_COMMAND) + " -G DEB --config " +
                           shell_quote(std::string(TNR_BUILD_DIR) + "/CPackConfig.cmake") + " -B " + shell_quote(out_dir.string()));
  if (r.exit_code != 0) return b.error = "cpack failed (" + std::to_string(r.exit_code) + "):\n" + r.out + r.err, b;
  for (const auto& e : std::filesystem::directory_iterator(out_dir))
    if (e.path().extension() == ".deb") {
      if (!b.file.empty()) return b.error = "cpack made more than one .deb in " + out_dir.string(), b;
      b.file = e.path();
    }
  if (b.file.empty()) b.error = "cpack made no .deb:\n" + r.out;
  return b;
}

}  // namespace tnr::test
