#pragma once
// What the deployment tests share (shell_quote is test_support's): a scoped environment variable, and the .deb
// that CPack makes of this build tree.
#include <filesystem>
#include <optional>
#include <string>

namespace tnr::test {

// Whether `name` is a program on PATH.
bool have_program(const std::string& name);

// Sets (or with nullopt unsets) an environment variable; the old value comes back on destruction.
class ScopedEnv {
 public:
  ScopedEnv(std::string name, const std::optional<std::string>& value);
  ~ScopedEnv();
  ScopedEnv(const ScopedEnv&) = delete;
  ScopedEnv& operator=(const ScopedEnv&) = delete;

 private:
  std::string name_;
  std::optional<std::string> old_;
};

struct BuiltDeb {
  std::filesystem::path file;  // the .deb, empty when `error` says why
  std::string error;
};
// Runs `cpack -G DEB` on this build tree's CPackConfig.cmake with `out_dir` as its output (and
// staging) folder: the package of what is built now, as `--target package` would make it.
BuiltDeb build_deb(const std::filesystem::path& out_dir);
// The one .deb in `dir`.
BuiltDeb find_deb(const std::filesystem::path& dir);
// The package for the tests: the one ctest's Package.Build made (in $TNR_TEST_DEB_DIR), or,
// without it (the test binary run by hand), one built now into `scratch`.
BuiltDeb package_for_tests(const std::filesystem::path& scratch);

}  // namespace tnr::test
