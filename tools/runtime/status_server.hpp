#pragma once
// `tnr status`'s server: a Unix stream socket (no network port) on which a running tnr answers
// each connection with one JSON line of its RunStatus, and closes it. Its own thread (a
// background thread: it may allocate); the runtime threads only publish the status.
//
// The socket is made mode 0660 and given group `tnr` when that group exists, so an operator
// in the group reads it without root (docs/status.md). A live socket at the path (another tnr
// answering) is left alone and this one serves nothing; a stale one is replaced.
#include <atomic>
#include <functional>
#include <memory>
#include <string>
#include <thread>

#include "runtime/run_status.hpp"

namespace tnr::runtime {

// Where the socket goes: $TNR_STATUS_SOCKET ("none": nowhere); else $RUNTIME_DIRECTORY/tnr.sock
// (systemd's RuntimeDirectory=tnr); else /run/tnr/tnr.sock when /run/tnr exists; else nowhere.
std::string default_status_socket();

class StatusServer {
 public:
  // `snapshot` is called on the server's thread for each request. Null with `error` when the
  // socket cannot be made (the run goes on without one: the caller says so).
  static std::unique_ptr<StatusServer> open(const std::string& path, std::function<RunStatus()> snapshot,
                                            std::string& error);
  ~StatusServer();  // stops the thread, removes the socket
  StatusServer(const StatusServer&) = delete;
  StatusServer& operator=(const StatusServer&) = delete;
  const std::string& path() const noexcept { return path_; }
  std::uint64_t served() const noexcept { return served_.load(); }

 private:
  StatusServer(int fd, std::string path, std::function<RunStatus()> snapshot);
  void run() noexcept;
  int fd_;
  std::string path_;
  std::function<RunStatus()> snapshot_;
  std::atomic<bool> quit_{false};
  std::atomic<std::uint64_t> served_{0};
  std::thread thread_;
};

// The JSON line a status request gets (also what `tnr status --json` prints).
std::string status_json(const RunStatus& s, double now_utc_s);

}  // namespace tnr::runtime
