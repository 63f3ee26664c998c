#include "test_support.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/wait.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <random>
#include <sstream>
#include <stdexcept>
#include <unistd.h>

namespace tnr::test {

std::filesystem::path data_path(std::string_view relative) {
  return std::filesystem::path(TNR_TEST_DATA_DIR) / relative;
}

std::filesystem::path monterey_pcap() {
  return data_path("kitware-veloview-monterey/monterey-first-100-packets.pcap");
}

TempDir::TempDir() {
  static std::atomic<int> counter{0};
  std::random_device rd;
  path_ = std::filesystem::temp_directory_path() /
          ("tnr-test-" + std::to_string(::getpid()) + "-" + std::to_string(counter++) + "-" + std::to_string(rd()));
  std::filesystem::create_directories(path_);
}

TempDir::~TempDir() {
  std::error_code ec;
  std::filesystem::remove_all(path_, ec);
}

std::vector<std::uint8_t> read_bytes(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + file.string());
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::vector<std::vector<double>> read_numeric_csv(const std::filesystem::path& file) {
  std::vector<std::vector<double>> rows;
  std::istringstream in(read_text(file));
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    std::vector<double> v;
    std::istringstream cells(line);
    for (std::string cell; std::getline(cells, cell, ',');) v.push_back(std::stod(cell));
    rows.push_back(std::move(v));
  }
  return rows;
}

std::string read_text(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + file.string());
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void write_bytes(const std::filesystem::path& file, const std::vector<std::uint8_t>& bytes) {
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  if (!out) throw std::runtime_error("cannot write " + file.string());
}

void write_text(const std::filesystem::path& file, std::string_view text) {
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  out << text;
  if (!out) throw std::runtime_error("cannot write " + file.string());
}

std::string cli_path() { return TNR_CLI_PATH; }
std::string config_dir() { return TNR_CONFIG_DIR; }
std::string build_dir() { return TNR_BUILD_DIR; }
std::string source_dir() { return TNR_SOURCE_DIR; }
std::string quoted_tnr_path() { return shell_quote(TNR_CLI_PATH); }

CommandResult run_tnr(const std::string& args) { return run_shell(quoted_tnr_path() + " " + args); }

CommandResult simulate_and_teach(const std::filesystem::path& dir, const std::string& world, double seconds,
                                 const std::string& map) {
  const std::string teach = shell_quote((dir / "teach").string());
  CommandResult r = run_tnr("sim --world " + shell_quote(world) + " --pass teach --seconds " + std::to_string(seconds) +
                            " --out " + teach);
  if (r.exit_code != 0) return r;
  return run_tnr("teach --lidar " + shell_quote((dir / "teach/lidar.pcap").string()) + " --base " +
                 shell_quote((dir / "teach/base.candump").string()) + " --out " + shell_quote((dir / map).string()));
}

CommandResult run_shell(const std::string& command_line) {
  TempDir tmp;
  const auto out_file = tmp / "stdout";
  const auto err_file = tmp / "stderr";
  const std::string cmd = command_line + " >'" + out_file.string() + "' 2>'" + err_file.string() + "' </dev/null";
  const int status = std::system(cmd.c_str());
  CommandResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  r.out = read_text(out_file);
  r.err = read_text(err_file);
  return r;
}



std::string shell_quote(const std::string& s) {
  std::string q(1, '\'');  // not "'" + ...: g++ 12's -Wrestrict false positive
  for (const char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + '\'';
}

std::uint16_t free_udp_port() {
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t n = sizeof a;
  const bool ok = fd >= 0 && ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0 &&
                  ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &n) == 0;
  if (fd >= 0) ::close(fd);
  return ok ? ntohs(a.sin_port) : 0;
}

}  // namespace tnr::test
