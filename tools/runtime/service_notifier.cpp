#include "runtime/service_notifier.hpp"

#include <systemd/sd-daemon.h>

#include <algorithm>
#include <cstdlib>

#include "tnr/localisation/background_thread.hpp"

namespace tnr::runtime {

ServiceNotifier::ServiceNotifier(ServiceHooks hooks) : hooks_(std::move(hooks)) {
  const char* socket = std::getenv("NOTIFY_SOCKET");
  if (!socket || !*socket) return;
  std::uint64_t usec = 0;
  if (sd_watchdog_enabled(0, &usec) > 0 && usec > 0) watchdog_ = std::chrono::microseconds(usec / 2);
  thread_ = std::thread([this] { run(); });
}

ServiceNotifier::~ServiceNotifier() {
  if (!thread_.joinable()) return;
  {
    std::lock_guard lock(mutex_);
    quit_ = true;
  }
  wake_.notify_all();
  thread_.join();
  sd_notify(0, "STOPPING=1");
}

void ServiceNotifier::run() {
  loc::run_as_background_thread();
  using Clock = std::chrono::steady_clock;
  constexpr auto kTick = std::chrono::milliseconds(100);
  const auto tick = watchdog_.count() > 0 ? std::min<Clock::duration>(kTick, watchdog_) : Clock::duration(kTick);
  bool ready_sent = false;
  auto next_ping = Clock::now(), next_status = Clock::now();
  std::unique_lock lock(mutex_);
  while (!wake_.wait_for(lock, tick, [this] { return quit_; })) {
    const auto now = Clock::now();
    if (!ready_sent && hooks_.ready && hooks_.ready()) {
      sd_notify(0, ("READY=1\nSTATUS=" + (hooks_.status ? hooks_.status() : std::string("running"))).c_str());
      ready_sent = true;
      next_status = now + std::chrono::seconds(1);
    }
    if (ready_sent && watchdog_.count() > 0 && now >= next_ping) {  // systemd watches from READY on
      next_ping = now + watchdog_;
      if (!hooks_.healthy || hooks_.healthy()) {
        sd_notify(0, "WATCHDOG=1");
        ++pings_;
      } else {
        ++withheld_;  // WatchdogSec without a ping: systemd restarts the service
      }
    }
    if (ready_sent && hooks_.status && now >= next_status) {
      next_status = now + std::chrono::seconds(1);
      sd_notify(0, ("STATUS=" + hooks_.status()).c_str());
    }
  }
}

}  // namespace tnr::runtime
