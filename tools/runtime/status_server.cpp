#include "runtime/status_server.hpp"

#include <grp.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "runtime/safety_monitor.hpp"
#include "tnr/localisation/background_thread.hpp"

namespace tnr::runtime {
namespace {

bool make_address(const std::string& path, sockaddr_un& a, std::string& error) {
  a = sockaddr_un{};
  a.sun_family = AF_UNIX;
  if (path.empty() || path.size() >= sizeof a.sun_path) {
    error = "status socket path empty or longer than " + std::to_string(sizeof a.sun_path - 1) + " bytes: " + path;
    return false;
  }
  std::memcpy(a.sun_path, path.c_str(), path.size() + 1);
  return true;
}

// Another process answering at `path`?
bool answers(const sockaddr_un& a) {
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return false;
  const bool live = ::connect(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a) == 0;
  ::close(fd);
  return live;
}

void give_to_group_tnr(const std::string& path) {
  group g{};
  group* found = nullptr;
  char buffer[4096];
  if (::getgrnam_r("tnr", &g, buffer, sizeof buffer, &found) == 0 && found)
    (void)::chown(path.c_str(), static_cast<uid_t>(-1), found->gr_gid);  // not ours to give: stays the user's group
}

double utc_now_s() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

}  // namespace

std::string_view to_string(RunState s) noexcept {
  switch (s) {
    case RunState::Starting: return "starting";
    case RunState::Teaching: return "teaching";
    case RunState::Acquiring: return "acquiring";
    case RunState::Repeating: return "repeating";
    case RunState::Stopped: return "stopped";
    case RunState::Completed: return "completed";
    case RunState::Finished: return "finished";
  }
  return "unknown";
}

std::string default_status_socket() {
  if (const char* p = std::getenv("TNR_STATUS_SOCKET"); p && *p) return std::string(p) == "none" ? "" : p;
  if (const char* d = std::getenv("RUNTIME_DIRECTORY"); d && *d) {
    const std::string dir(d);
    return dir.substr(0, dir.find(':')) + "/tnr.sock";  // systemd lists several with ':'
  }
  std::error_code ec;
  if (std::filesystem::is_directory("/run/tnr", ec)) return "/run/tnr/tnr.sock";
  return {};
}

std::unique_ptr<StatusServer> StatusServer::open(const std::string& path, std::function<RunStatus()> snapshot,
                                                 std::string& error) {
  sockaddr_un a;
  if (!make_address(path, a, error)) return nullptr;
  if (answers(a)) {
    error = "another tnr answers at " + path + ": this one serves no status";
    return nullptr;
  }
  struct stat st{};
  if (::lstat(path.c_str(), &st) == 0) {
    if (!S_ISSOCK(st.st_mode)) {
      error = path + " exists and is not a socket: no status socket";
      return nullptr;
    }
    ::unlink(path.c_str());  // a stale socket a killed tnr left
  }
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
  if (fd < 0 || ::bind(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a) != 0 || ::listen(fd, 8) != 0) {
    error = "status socket " + path + ": " + std::strerror(errno);
    if (fd >= 0) ::close(fd);
    return nullptr;
  }
  ::chmod(path.c_str(), 0660);
  give_to_group_tnr(path);
  return std::unique_ptr<StatusServer>(new StatusServer(fd, path, std::move(snapshot)));
}

StatusServer::StatusServer(int fd, std::string path, std::function<RunStatus()> snapshot)
    : fd_(fd), path_(std::move(path)), snapshot_(std::move(snapshot)), thread_([this] { run(); }) {}

StatusServer::~StatusServer() {
  quit_ = true;
  thread_.join();
  ::close(fd_);
  ::unlink(path_.c_str());
}

void StatusServer::run() noexcept {
  loc::run_as_background_thread();
  while (!quit_) {
    pollfd p{fd_, POLLIN, 0};
    if (::poll(&p, 1, 100) <= 0) continue;
    const int client = ::accept4(fd_, nullptr, nullptr, SOCK_CLOEXEC);
    if (client < 0) continue;
    // A reader that does not read cannot hold the server up for long.
    const timeval timeout{0, 200000};
    ::setsockopt(client, SOL_SOCKET, SO_SNDTIMEO, &timeout, sizeof timeout);
    try {
      const std::string line = status_json(snapshot_(), utc_now_s()) + "\n";
      (void)::send(client, line.data(), line.size(), MSG_NOSIGNAL);
      ++served_;
    } catch (const std::exception&) {
      // Out of memory formatting one line: that client gets nothing; the run goes on.
    }
    ::close(client);
  }
}

std::string status_json(const RunStatus& s, double now_utc_s) {
  nlohmann::json causes = nlohmann::json::array();
  for (std::size_t r = 0; r < kStopReasonCount; ++r)
    if (s.causes & (1u << r)) causes.push_back(to_string(static_cast<StopReason>(r)));
  const nlohmann::json last_stop = s.last_stop_reason < kStopReasonCount
                                       ? nlohmann::json(to_string(static_cast<StopReason>(s.last_stop_reason)))
                                       : nlohmann::json(nullptr);
  const nlohmann::json j = {{"state", std::string(to_string(s.state))},
                            {"pid", static_cast<long>(::getpid())},
                            {"driving", s.driving},
                            {"causes", causes},
                            {"localised", s.localised},
                            {"node_index", s.node_index},
                            {"node_id", s.node_id},
                            {"nodes", s.nodes},
                            {"lap", s.lap},
                            {"along_track_m", s.along_track_m},
                            {"cross_track_m", s.cross_track_m},
                            {"inlier_ratio", s.inlier_ratio},
                            {"residual_m", s.residual_m},
                            {"speed_m_s", s.speed_m_s},
                            {"distance_m", s.distance_m},
                            {"scans", s.scans},
                            {"localised_scans", s.localised_scans},
                            {"stops", s.stops},
                            {"last_stop", last_stop},
                            {"scan_to_pose_ms", s.scan_to_pose_ms},
                            {"scan_to_pose_max_ms", s.scan_to_pose_max_ms},
                            {"uptime_s", s.started_utc_s > 0 ? now_utc_s - s.started_utc_s : 0.0},
                            {"age_s", s.updated_utc_s > 0 ? now_utc_s - s.updated_utc_s : -1.0}};
  return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

}  // namespace tnr::runtime
