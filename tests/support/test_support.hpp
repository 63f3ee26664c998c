#pragma once
// Helpers shared by the test executables: data paths, scratch folders, running the CLI.
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace tnr::test {

// A file under tests/data/.
std::filesystem::path data_path(std::string_view relative);
// The monterey capture (real HDL-32E, VeloView test data, Apache-2.0).
std::filesystem::path monterey_pcap();

// A fresh scratch folder, removed with everything in it when the object dies.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(std::string_view name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

std::vector<std::uint8_t> read_bytes(const std::filesystem::path& file);
std::string read_text(const std::filesystem::path& file);
// A CSV of numbers (groundtruth.csv, NODES.csv): its rows after the header, each cell as a double.
std::vector<std::vector<double>> read_numeric_csv(const std::filesystem::path& file);
void write_bytes(const std::filesystem::path& file, const std::vector<std::uint8_t>& bytes);
void write_text(const std::filesystem::path& file, std::string_view text);

struct CommandResult {
  int exit_code = -1;
  std::string out;  // stdout
  std::string err;  // stderr
};
// Runs the built `tnr` with the given arguments (a shell word list, already quoted).
CommandResult run_tnr(const std::string& args);
// A UDP port free on 127.0.0.1 a moment ago (a served robot's lidar goes there, not to 2368,
// where a test of another build on this machine might be listening).
std::uint16_t free_udp_port();
// Runs a shell command line (for what run_tnr cannot express, e.g. a `timeout` prefix).
CommandResult run_shell(const std::string& command_line);
// `s` single-quoted for a shell command line (a quote inside it too).
std::string shell_quote(const std::string& s);
// A path, single-quoted for a shell command line.
inline std::string q(const std::filesystem::path& p) { return shell_quote(p.string()); }
// Where this build's pieces are (compiled into test_support.cpp alone, so that no other test
// file's compile flags hold an absolute path and a clone in another folder still hits ccache).
std::string cli_path();     // the built `tnr`
std::string config_dir();   // the source tree's config/
std::string build_dir();    // the top build folder
std::string source_dir();   // the top source folder
// `tnr sim --world W --pass teach --seconds S --out DIR/teach`, then `tnr teach` of it into
// DIR/MAP: the first step's result that failed, else the teach's.
CommandResult simulate_and_teach(const std::filesystem::path& dir, const std::string& world, double seconds,
                                 const std::string& map = "map.tnrmap");
// The built `tnr`, single-quoted for a shell command line.
std::string quoted_tnr_path();

}  // namespace tnr::test
