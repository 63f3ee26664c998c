// tnr status: what a running `tnr repeat` / `tnr teach` is doing, read over its status socket
// (runtime/status_server.hpp; docs/status.md). Exit 0 with the state, 3 when nothing answers.
#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "runtime/status_server.hpp"
#include "tnr/cli_support.hpp"

namespace tnr::tools {
namespace {

constexpr int kExitNotRunning = 3;  // as `systemctl status` says of a unit not running

struct StatusOptions {
  std::string socket;
  bool json = false;
};

// The server's one line; empty with `error` when nothing answers.
std::string fetch(const std::string& path, std::string& error) {
  sockaddr_un a{};
  a.sun_family = AF_UNIX;
  if (path.size() >= sizeof a.sun_path) {
    error = "socket path too long: " + path;
    return {};
  }
  std::memcpy(a.sun_path, path.c_str(), path.size() + 1);
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0 || ::connect(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a) != 0) {
    error = "no tnr is running: nothing answers at " + path + " (" + std::strerror(errno) + ")";
    if (fd >= 0) ::close(fd);
    return {};
  }
  std::string line;
  char buffer[4096];
  for (;;) {
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, 2000) <= 0) break;
    const ssize_t n = ::recv(fd, buffer, sizeof buffer, 0);
    if (n <= 0) break;
    line.append(buffer, static_cast<std::size_t>(n));
  }
  ::close(fd);
  if (line.empty()) error = path + " answered nothing";
  return line;
}

void print_human(const nlohmann::json& j) {
  std::string causes;
  for (const auto& c : j["causes"]) causes += (causes.empty() ? "" : ",") + c.get<std::string>();
  std::printf("tnr (pid %ld): %s%s%s\n", j["pid"].get<long>(), j["state"].get<std::string>().c_str(),
              causes.empty() ? "" : " (", causes.empty() ? "" : (causes + ")").c_str());
  if (j["state"] == "teaching") {  // a teach has nodes made so far, not a node it localises against
    std::printf("  %llu nodes (last id %u), %.1f m taught, %llu scans, scan %.1f ms (worst %.1f), up %.0f s\n",
                j["nodes"].get<unsigned long long>(), j["node_id"].get<unsigned>(), j["distance_m"].get<double>(),
                j["scans"].get<unsigned long long>(), j["scan_to_pose_ms"].get<double>(),
                j["scan_to_pose_max_ms"].get<double>(), j["uptime_s"].get<double>());
    return;
  }
  std::printf("  node %u (id %u) of %llu, lap %u, along %.2f m, cross %+.3f m, %s (inliers %.2f, residual %.3f m)\n",
              j["node_index"].get<unsigned>(), j["node_id"].get<unsigned>(), j["nodes"].get<unsigned long long>(),
              j["lap"].get<unsigned>() + 1, j["along_track_m"].get<double>(), j["cross_track_m"].get<double>(),
              j["localised"].get<bool>() ? "localised" : "not localised", j["inlier_ratio"].get<double>(),
              j["residual_m"].get<double>());
  const std::string last = j["last_stop"].is_null() ? "none" : j["last_stop"].get<std::string>();
  std::printf("  %llu scans (%llu localised), scan->pose %.1f ms (worst %.1f), %.2f m/s, %.1f m driven, %llu stops (last: %s), up %.0f s\n",
              j["scans"].get<unsigned long long>(), j["localised_scans"].get<unsigned long long>(),
              j["scan_to_pose_ms"].get<double>(), j["scan_to_pose_max_ms"].get<double>(), j["speed_m_s"].get<double>(),
              j["distance_m"].get<double>(), j["stops"].get<unsigned long long>(), last.c_str(), j["uptime_s"].get<double>());
}

int run_status(const StatusOptions& o) {
  const std::string path = o.socket.empty() ? runtime::default_status_socket() : o.socket;
  if (path.empty())
    return fail("status", kExitNotRunning,
                "no status socket to ask: /run/tnr does not exist and TNR_STATUS_SOCKET is not set");
  std::string error;
  const std::string line = fetch(path, error);
  if (line.empty()) return fail("status", kExitNotRunning, error);
  const nlohmann::json j = nlohmann::json::parse(line, nullptr, false);
  if (j.is_discarded() || !j.is_object() || !j.contains("state"))
    return fail("status", kExitRuntime, path + " answered what is not a tnr status: " + line.substr(0, 80));
  if (o.json) print_json(j);
  else print_human(j);
  return kExitOk;
}

}  // namespace

void add_status_command(CLI::App& root, CommandList& commands) {
  auto o = std::make_shared<StatusOptions>();
  CLI::App* app = root.add_subcommand(
      "status", "What a running tnr repeat / teach is doing (its status socket; exit 3 when none runs)");
  app->add_option("--socket", o->socket,
                  "The status socket (default: $TNR_STATUS_SOCKET, $RUNTIME_DIRECTORY/tnr.sock, /run/tnr/tnr.sock)");
  app->add_flag("--json", o->json, "Print the status as one JSON object");
  commands.push_back({app, [o] { return run_status(*o); }});
}

}  // namespace tnr::tools
