#pragma once
// The service side of `tnr teach` and of a replayed `tnr repeat` (the drive has its own, from
// the control loop's state: repeat_drive.cpp): the pass loop publishes a RunStatus per scan;
// `tnr status` reads it over the status socket and systemd gets READY at the first scan and a
// watchdog ping while scans keep coming (within kStallS).
#include <atomic>
#include <chrono>
#include <cstdio>
#include <memory>
#include <string>

#include "runtime/latest_slot.hpp"
#include "runtime/run_status.hpp"
#include "runtime/service_notifier.hpp"
#include "runtime/status_server.hpp"

namespace tnr::tools {

class LoopService {
 public:
  // A pass loop silent this long is stalled (a live lidar gives 10 scans a second).
  static constexpr double kStallS = 5.0;

  explicit LoopService(const char* command) : started_s_(now_s()) {
    if (const std::string path = runtime::default_status_socket(); !path.empty()) {
      std::string error;
      server_ = runtime::StatusServer::open(path, [this] { return snapshot(); }, error);
      if (!server_) std::fprintf(stderr, "tnr %s: %s\n", command, error.c_str());
    }
    runtime::RunStatus s;
    s.started_utc_s = started_s_;
    slot_.publish(s);  // "starting" until the first scan
    runtime::ServiceHooks hooks;
    hooks.ready = [this] { return slot_.version() > 1; };
    hooks.healthy = [this] { return now_s() - last_s_.load() < kStallS; };
    hooks.status = [this, command] {
      const runtime::RunStatus s = snapshot();
      return std::string(command) + " " + std::string(runtime::to_string(s.state)) + ": " + std::to_string(s.scans) +
             " scans, node " + std::to_string(s.node_id);
    };
    notifier_ = std::make_unique<runtime::ServiceNotifier>(std::move(hooks));
  }
  // From the pass loop only (one writer).
  void publish(runtime::RunStatus s) noexcept {
    s.started_utc_s = started_s_;
    s.updated_utc_s = now_s();
    last_s_.store(s.updated_utc_s);
    slot_.publish(s);
  }
  double started_s() const noexcept { return started_s_; }

  static double now_s() noexcept {
    return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
  }

 private:
  runtime::RunStatus snapshot() const noexcept {
    runtime::RunStatus s;
    slot_.read(s);
    return s;
  }
  double started_s_;
  std::atomic<double> last_s_{0};
  runtime::LatestSlot<runtime::RunStatus> slot_;
  std::unique_ptr<runtime::StatusServer> server_;  // after the slot: stopped before it goes
  std::unique_ptr<runtime::ServiceNotifier> notifier_;
};

}  // namespace tnr::tools
