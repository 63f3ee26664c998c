// ServiceNotifier against a real notify socket, as systemd gives one (NOTIFY_SOCKET, a Unix
// datagram socket; WATCHDOG_USEC / WATCHDOG_PID): READY=1 once ready, WATCHDOG=1 pings while
// healthy and none while not, STOPPING=1 at the end; no thread at all without NOTIFY_SOCKET.
#include <gtest/gtest.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include "runtime/service_notifier.hpp"
#include "test_support.hpp"

namespace {

using tnr::runtime::ServiceHooks;
using tnr::runtime::ServiceNotifier;

// The service manager's end: a datagram socket at a path, read with a timeout.
class NotifySocket {
 public:
  explicit NotifySocket(const std::string& path) : path_(path) {
    fd_ = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    sockaddr_un a{};
    a.sun_family = AF_UNIX;
    std::memcpy(a.sun_path, path.c_str(), path.size() + 1);
    bound_ = ::bind(fd_, reinterpret_cast<const sockaddr*>(&a), sizeof a) == 0;
  }
  ~NotifySocket() { ::close(fd_); }
  bool bound() const { return bound_; }
  // The datagrams that arrive within `ms`.
  std::vector<std::string> read_for(int ms) {
    std::vector<std::string> out;
    const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(ms);
    while (std::chrono::steady_clock::now() < until) {
      pollfd p{fd_, POLLIN, 0};
      if (::poll(&p, 1, 10) <= 0) continue;
      char b[512];
      const ssize_t n = ::recv(fd_, b, sizeof b, 0);
      if (n > 0) out.emplace_back(b, static_cast<std::size_t>(n));
    }
    return out;
  }

 private:
  std::string path_;
  int fd_ = -1;
  bool bound_ = false;
};

int count_of(const std::vector<std::string>& m, const std::string& what) {
  int n = 0;
  for (const auto& s : m) n += s.find(what) != std::string::npos;
  return n;
}

TEST(ServiceNotifier, SaysReadyOncePingsTheWatchdogOnlyWhileHealthyAndSaysStopping) {
  tnr::test::TempDir dir;
  const std::string path = (dir.path() / "notify").string();
  NotifySocket manager(path);
  ASSERT_TRUE(manager.bound());
  ::setenv("NOTIFY_SOCKET", path.c_str(), 1);
  ::setenv("WATCHDOG_USEC", "200000", 1);  // WatchdogSec=0.2: a ping every 0.1 s
  ::setenv("WATCHDOG_PID", std::to_string(::getpid()).c_str(), 1);
  std::atomic<bool> ready{false}, healthy{true};
  ServiceHooks hooks;
  hooks.ready = [&] { return ready.load(); };
  hooks.healthy = [&] { return healthy.load(); };
  hooks.status = [] { return std::string("repeating"); };
  {
    ServiceNotifier notifier(hooks);
    ASSERT_TRUE(notifier.active());
    EXPECT_TRUE(notifier.watchdog());
    auto m = manager.read_for(300);
    EXPECT_EQ(count_of(m, "READY=1"), 0);  // not ready: nothing, no pings either
    EXPECT_EQ(count_of(m, "WATCHDOG=1"), 0);
    ready = true;
    m = manager.read_for(700);
    EXPECT_EQ(count_of(m, "READY=1"), 1);
    EXPECT_EQ(count_of(m, "STATUS=repeating"), 1);  // READY's own STATUS= line
    EXPECT_GE(count_of(m, "WATCHDOG=1"), 4);         // ~7 in 0.7 s
    healthy = false;  // a stalled control loop
    manager.read_for(150);
    m = manager.read_for(500);
    EXPECT_EQ(count_of(m, "WATCHDOG=1"), 0);
    EXPECT_GT(notifier.withheld(), 2u);
  }
  EXPECT_EQ(count_of(manager.read_for(100), "STOPPING=1"), 1);
  ::unsetenv("NOTIFY_SOCKET");
  ::unsetenv("WATCHDOG_USEC");
  ::unsetenv("WATCHDOG_PID");
}

TEST(ServiceNotifier, WithoutAServiceManagerThereIsNoThread) {
  ::unsetenv("NOTIFY_SOCKET");
  ServiceHooks hooks;
  hooks.ready = [] { return true; };
  const ServiceNotifier notifier(hooks);
  EXPECT_FALSE(notifier.active());
}

}  // namespace
