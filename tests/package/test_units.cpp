// The systemd units (packaging/systemd/): systemd-analyze accepts them, the command lines they
// run are ones tnr accepts with the sources tnr.env names, and they keep the service's limits.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <iterator>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "package_support.hpp"
#include "test_support.hpp"

namespace {

namespace fs = std::filesystem;
using tnr::test::run_shell;
using tnr::test::shell_quote;
using tnr::test::TempDir;

const fs::path kUnits = fs::path(TNR_PACKAGING_DIR) / "systemd";

// A unit's `Key=value` lines (the last one wins, as for systemd's single-valued keys).
std::map<std::string, std::string> unit_keys(const fs::path& file) {
  std::map<std::string, std::string> keys;
  std::istringstream in(tnr::test::read_text(file));
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#' || line[0] == '[') continue;
    const auto eq = line.find('=');
    if (eq != std::string::npos) keys[line.substr(0, eq)] = line.substr(eq + 1);
  }
  return keys;
}

// The shell command an ExecStart=/bin/sh -c '...' runs, with systemd's escapes undone as systemd
// does: %i the instance, %% a %, $$ a $.
std::string shell_command_of(const std::string& exec_start, const std::string& instance) {
  const std::string prefix = "/bin/sh -c '";
  if (exec_start.rfind(prefix, 0) != 0 || exec_start.back() != '\'') return {};
  const std::string quoted = exec_start.substr(prefix.size(), exec_start.size() - prefix.size() - 1);
  std::string out;
  for (std::size_t i = 0; i < quoted.size(); ++i) {
    const char c = quoted[i], next = i + 1 < quoted.size() ? quoted[i + 1] : '\0';
    if (c == '%' && next == 'i') out += instance, ++i;
    else if ((c == '%' && next == '%') || (c == '$' && next == '$')) out += c, ++i;
    else out += c;
  }
  return out;
}

// `env KEY=VALUE ...` for the variables packaging/tnr.env sets (systemd's EnvironmentFile syntax).
std::string env_file_prefix() {
  std::string prefix = "env";
  std::istringstream in(tnr::test::read_text(fs::path(TNR_PACKAGING_DIR) / "tnr.env"));
  for (std::string line; std::getline(in, line);)
    if (!line.empty() && line[0] != '#' && line.find('=') != std::string::npos) prefix.append(" ").append(shell_quote(line));
  return prefix;
}

// Runs a unit's command line with the built tnr for /usr/bin/tnr and `state` for /var/lib/tnr.
tnr::test::CommandResult run_unit_command(const std::string& unit, const fs::path& state) {
  std::string cmd = shell_command_of(unit_keys(kUnits / unit)["ExecStart"], "test-route");
  EXPECT_FALSE(cmd.empty()) << unit << ": ExecStart is not /bin/sh -c '...'";
  cmd = std::regex_replace(cmd, std::regex("/usr/bin/tnr"), tnr::test::quoted_tnr_path());
  cmd = std::regex_replace(cmd, std::regex("/var/lib/tnr"), state.string());
  return run_shell(env_file_prefix() + " timeout 30 /bin/sh -c " + shell_quote(cmd));
}

TEST(Units, SystemdAnalyzeVerifyAcceptsThem) {
  if (!tnr::test::have_program("systemd-analyze")) GTEST_SKIP() << "systemd-analyze is not installed (Debian package systemd)";
  // A copy, so the template is verified as an instance (tnr-repeat@test-route.service) and the
  // messages about these files are told apart by their folder.
  TempDir dir;
  for (const char* unit : {"tnr-repeat@.service", "tnr-teach.service"}) fs::copy_file(kUnits / unit, dir / unit);
  const auto r = run_shell("systemd-analyze verify --man=no " + shell_quote((dir / "tnr-repeat@test-route.service").string()) + " " +
                           shell_quote((dir / "tnr-teach.service").string()) + " 2>&1");
  EXPECT_EQ(r.exit_code, 0) << r.out;
  // systemd-analyze only warns (exit 0) about an unknown key or a bad value, naming the file or
  // the unit: no message may be about these (other units on this machine may have their own).
  std::istringstream lines(r.out);
  for (std::string line; std::getline(lines, line);)
    for (const std::string& ours : {dir.path().string(), std::string("tnr-repeat@"), std::string("tnr-teach")})
      EXPECT_EQ(line.find(ours), std::string::npos) << line;
}

TEST(Units, TheRepeatCommandLineIsOneTnrAcceptsWithTnrEnvsSources) {
  // The arguments parse and the sources from tnr.env are taken: tnr gets as far as the map,
  // which the empty state folder lacks (before any socket is opened).
  TempDir state;
  const auto r = run_unit_command("tnr-repeat@.service", state.path());
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_EQ(r.err.find("see tnr --help"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find((state / "maps/test-route.tnrmap").string()), std::string::npos) << r.err;
}

TEST(Units, TheTeachCommandLineIsOneTnrAcceptsAndNamesTheMapByItsStartTime) {
  // tnr gets as far as writing the map, into the teach/ folder the empty state folder lacks.
  TempDir state;
  const auto r = run_unit_command("tnr-teach.service", state.path());
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_EQ(r.err.find("see tnr --help"), std::string::npos) << r.err;
  const auto at = r.err.find((state / "teach/").string());
  ASSERT_NE(at, std::string::npos) << r.err;
  EXPECT_TRUE(std::regex_search(r.err.substr(at), std::regex("^[^ ]*/teach/[0-9]{8}T[0-9]{6}Z\\.tnrmap"))) << r.err;
}

TEST(Units, RunAsTnrWithOnlyCapNetRawOnAReadOnlySystem) {
  for (const char* unit : {"tnr-repeat@.service", "tnr-teach.service"}) {
    auto k = unit_keys(kUnits / unit);
    SCOPED_TRACE(unit);
    EXPECT_EQ(k["Type"], "notify");
    EXPECT_EQ(k["NotifyAccess"], "main");
    EXPECT_EQ(k["WatchdogSec"], "2s");
    EXPECT_EQ(k["User"], "tnr");
    EXPECT_EQ(k["Group"], "tnr");
    EXPECT_EQ(k["CapabilityBoundingSet"], "CAP_NET_RAW");
    EXPECT_EQ(k["AmbientCapabilities"], "CAP_NET_RAW");
    EXPECT_EQ(k["NoNewPrivileges"], "yes");
    EXPECT_EQ(k["ProtectSystem"], "strict");
    EXPECT_EQ(k["ProtectHome"], "yes");
    EXPECT_EQ(k["PrivateTmp"], "yes");
    EXPECT_EQ(k["ReadWritePaths"], "/var/lib/tnr");
    EXPECT_EQ(k["RuntimeDirectory"], "tnr");
    EXPECT_EQ(k["RuntimeDirectoryMode"], "0750");
    EXPECT_EQ(k["RuntimeDirectoryPreserve"], "yes");
    EXPECT_EQ(k["Restart"], "on-failure");
    EXPECT_EQ(k["StandardOutput"], "journal");
    EXPECT_EQ(k["EnvironmentFile"], "/etc/tnr/tnr.env");
  }
}

TEST(Units, ADriveThatStoppedByItsOwnRuleIsNotRestarted) {
  // Exit 1: the route was not completed (a safety stop); exit 2: bad input. A restart would set
  // the robot off again by itself.
  auto k = unit_keys(kUnits / "tnr-repeat@.service");
  std::istringstream codes(k["RestartPreventExitStatus"]);
  std::vector<std::string> prevented{std::istream_iterator<std::string>(codes), std::istream_iterator<std::string>()};
  EXPECT_NE(std::find(prevented.begin(), prevented.end(), "1"), prevented.end()) << k["RestartPreventExitStatus"];
  EXPECT_NE(std::find(prevented.begin(), prevented.end(), "2"), prevented.end()) << k["RestartPreventExitStatus"];
}

}  // namespace
