#pragma once
// systemd's notify protocol (sd_notify(3), libsystemd) for the units of docs/deploy.md
// (Type=notify, WatchdogSec=), from a background thread of its own:
//   READY=1 once `ready()` holds (the map loaded, the sensors live: a scan localised or not,
//     the control loop running), with a STATUS= line for `systemctl status`;
//   WATCHDOG=1 every half WatchdogSec, only while `healthy()` holds (the control loop and
//     perception on time), so a stalled runtime thread lets systemd restart the service, which
//     starts stopped, never driving;
//   STOPPING=1 when it goes.
// Without a service manager (NOTIFY_SOCKET unset: a run by hand) there is no thread at all.
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
#include <string>
#include <thread>

namespace tnr::runtime {

struct ServiceHooks {
  std::function<bool()> ready;         // READY=1 the first time it is true
  std::function<bool()> healthy;       // a watchdog ping only while true
  std::function<std::string()> status; // the STATUS= line (each second)
};

class ServiceNotifier {
 public:
  explicit ServiceNotifier(ServiceHooks hooks);
  ~ServiceNotifier();  // STOPPING=1
  ServiceNotifier(const ServiceNotifier&) = delete;
  ServiceNotifier& operator=(const ServiceNotifier&) = delete;
  bool active() const noexcept { return thread_.joinable(); }
  bool watchdog() const noexcept { return watchdog_.count() > 0; }
  std::uint64_t pings() const noexcept { return pings_.load(); }
  std::uint64_t withheld() const noexcept { return withheld_.load(); }  // pings held back: unhealthy

 private:
  void run();
  ServiceHooks hooks_;
  std::chrono::microseconds watchdog_{0};
  std::atomic<std::uint64_t> pings_{0}, withheld_{0};
  std::mutex mutex_;
  std::condition_variable wake_;
  bool quit_ = false;
  std::thread thread_;
};

}  // namespace tnr::runtime
