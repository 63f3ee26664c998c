#include "tnr/drivers/socketcan_bus.hpp"

#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <boost/asio/generic/raw_protocol.hpp>
#include <boost/asio/io_context.hpp>
#include <cerrno>
#include <cstddef>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <utility>
#include <vector>

namespace tnr::drivers {
namespace {

namespace asio = boost::asio;
using Clock = std::chrono::steady_clock;

static_assert(sizeof(fw::can::Frame) == sizeof(can_frame) && alignof(fw::can::Frame) == alignof(can_frame));
static_assert(offsetof(fw::can::Frame, data) == offsetof(can_frame, data));
static_assert(fw::can::kEffFlag == CAN_EFF_FLAG && fw::can::kRtrFlag == CAN_RTR_FLAG &&
              fw::can::kErrFlag == CAN_ERR_FLAG && fw::can::kErrFlag == CAN_INV_FILTER);
static_assert(kCanErrorFrameMask == (CAN_ERR_TX_TIMEOUT | CAN_ERR_CRTL | CAN_ERR_PROT | CAN_ERR_TRX | CAN_ERR_ACK |
                                     CAN_ERR_BUSOFF | CAN_ERR_RESTARTED | CAN_ERR_CNT));

double host_utc_now_s() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) * 1e-9;
}

// The socket's address family and protocol, for Asio's bookkeeping (0 where unknown).
asio::generic::raw_protocol protocol_of(int fd) noexcept {
  int domain = 0, protocol = 0;
  socklen_t n = sizeof domain;
  ::getsockopt(fd, SOL_SOCKET, SO_DOMAIN, &domain, &n);
  n = sizeof protocol;
  ::getsockopt(fd, SOL_SOCKET, SO_PROTOCOL, &protocol, &n);
  return asio::generic::raw_protocol(domain, protocol);
}

}  // namespace

bool can_frame_passes(const CanBusOptions& options, const fw::can::Frame& frame) noexcept {
  if (frame.error()) return options.error_frames && (frame.can_id & kCanErrorFrameMask) != 0;
  if (options.filters.empty()) return true;
  for (const CanBusOptions::Filter& f : options.filters) {
    if ((f.mask & CAN_ERR_FLAG) != 0) continue;  // the kernel files such an entry as an error filter
    const bool inverted = (f.id & CAN_INV_FILTER) != 0;
    const bool match = (frame.can_id & f.mask) == (f.id & ~CAN_INV_FILTER & f.mask);
    if (match != inverted) return true;
  }
  return false;
}

// Asio owns the descriptor (closing it, setting it non-blocking) and sends through
// socket_ops::send, which adds MSG_NOSIGNAL: a vanished peer is an error, never SIGPIPE.
// The protocol object only labels the handle; nothing is opened or bound through it.
struct SocketCanBus::Impl {
  asio::io_context io;
  asio::generic::raw_protocol::socket socket{io};
  int fd = -1;  // the socket's native handle, for ppoll() and recvmsg()
};

SocketCanBus::SocketCanBus(const CanBusOptions& options, std::string uri)
    : impl_(std::make_unique<Impl>()), options_(options), uri_(std::move(uri)) {}

SocketCanBus::~SocketCanBus() = default;

int SocketCanBus::native_handle() const noexcept { return impl_->fd; }

SocketCanOpenResult SocketCanBus::from_descriptor(int fd, const CanBusOptions& options, std::string uri) {
  SocketCanOpenResult r;
  std::unique_ptr<SocketCanBus> bus(new SocketCanBus(options, std::move(uri)));
  boost::system::error_code ec;
  if (bus->impl_->socket.assign(protocol_of(fd), fd, ec)) {
    ::close(fd);
    r.error = bus->uri_ + ": cannot take the descriptor: " + ec.message();
    return r;
  }
  if (bus->impl_->socket.non_blocking(true, ec)) {
    r.error = bus->uri_ + ": cannot make the descriptor non-blocking: " + ec.message();
    return r;
  }
  bus->impl_->fd = fd;
  // Receive times are an extra: without them stamps come from the host clock at read time.
  const int on = 1;
  ::setsockopt(fd, SOL_SOCKET, SO_TIMESTAMPNS, &on, sizeof on);
  bus->kernel_filtering_ = false;
  r.bus = std::move(bus);
  return r;
}

SocketCanOpenResult SocketCanBus::open_interface(std::string_view interface, const CanBusOptions& options) {
  SocketCanOpenResult r;
  const std::string name(interface);
  const std::string uri = "can://" + name;
  if (name.empty() || name.size() >= IFNAMSIZ || name.find_first_of(" \t/\n") != std::string::npos) {
    r.error = uri + ": an interface name is 1..15 characters without spaces or '/'";
    r.bad_input = true;
    return r;
  }
  if (options.filters.size() > CAN_RAW_FILTER_MAX) {
    r.error = uri + ": at most " + std::to_string(CAN_RAW_FILTER_MAX) + " filters";
    r.bad_input = true;
    return r;
  }
  const int fd = ::socket(PF_CAN, SOCK_RAW | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0) {
    const int e = errno;
    if (e == EAFNOSUPPORT || e == EPROTONOSUPPORT) {
      r.error = uri + ": this kernel has no AF_CAN (socket(PF_CAN, SOCK_RAW, CAN_RAW): " + std::strerror(e) +
                "); load the can and can_raw modules (modprobe can_raw)";
    } else {
      r.error = uri + ": socket(PF_CAN, SOCK_RAW, CAN_RAW): " + std::strerror(e);
    }
    return r;
  }
  auto failed = [&](const std::string& what, int e) {
    ::close(fd);
    r.error = uri + ": " + what + ": " + std::strerror(e);
    return std::move(r);
  };
  int ifindex = 0;  // 0 = every CAN interface
  if (name != "any") {
    ifreq ifr{};
    std::memcpy(ifr.ifr_name, name.c_str(), name.size() + 1);
    if (::ioctl(fd, SIOCGIFINDEX, &ifr) < 0) {
      const int e = errno;
      if (e == ENODEV) {
        return failed("no such interface (SIOCGIFINDEX; a virtual one: ip link add dev " + name +
                          " type vcan && ip link set up " + name + ")",
                      e);
      }
      return failed("SIOCGIFINDEX", e);
    }
    ifindex = ifr.ifr_ifindex;
  }
  if (!options.filters.empty()) {
    std::vector<can_filter> filters;
    filters.reserve(options.filters.size());
    for (const CanBusOptions::Filter& f : options.filters) filters.push_back({f.id, f.mask});
    if (::setsockopt(fd, SOL_CAN_RAW, CAN_RAW_FILTER, filters.data(),
                     static_cast<socklen_t>(filters.size() * sizeof(can_filter))) != 0) {
      return failed("CAN_RAW_FILTER", errno);
    }
  }
  if (options.error_frames) {
    const can_err_mask_t mask = kCanErrorFrameMask;
    if (::setsockopt(fd, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &mask, sizeof mask) != 0) {
      return failed("CAN_RAW_ERR_FILTER", errno);
    }
  }
  const int on = 1;
  if (::setsockopt(fd, SOL_SOCKET, SO_TIMESTAMPNS, &on, sizeof on) != 0) return failed("SO_TIMESTAMPNS", errno);
  sockaddr_can address{};
  address.can_family = AF_CAN;
  address.can_ifindex = ifindex;
  if (::bind(fd, reinterpret_cast<const sockaddr*>(&address), sizeof address) != 0) return failed("bind", errno);

  SocketCanOpenResult d = from_descriptor(fd, options, uri);
  if (d.bus) d.bus->kernel_filtering_ = true;
  return d;
}

CanReadStatus SocketCanBus::fail(const char* what, int error) noexcept {
  std::snprintf(message_.data(), message_.size(), "%s: %s", what, std::strerror(error));
  return CanReadStatus::Error;
}

int SocketCanBus::receive(TimedFrame& out) noexcept {
  const int fd = impl_->fd;
  for (;;) {
    iovec iov{&out.frame, sizeof out.frame};
    msghdr msg{};
    msg.msg_iov = &iov;
    msg.msg_iovlen = 1;
    msg.msg_control = control_.data();
    msg.msg_controllen = control_.size();
    const ssize_t n = ::recvmsg(fd, &msg, MSG_DONTWAIT | MSG_TRUNC);
    if (n < 0) {
      if (errno == EAGAIN || errno == EWOULDBLOCK) return 0;
      if (errno == EINTR) continue;
      fail("recvmsg", errno);
      return -1;
    }
    if (n == 0) return -2;  // a SOCK_SEQPACKET peer closed (a CAN socket never reads 0 bytes)
    if (n != static_cast<ssize_t>(sizeof out.frame) || (msg.msg_flags & MSG_TRUNC) != 0) {
      ++counters_.malformed;
      std::snprintf(message_.data(), message_.size(), "a %zd-byte record is not a 16-byte can_frame: skipped", n);
      continue;
    }
    bool stamped = false;
    for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
      if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SCM_TIMESTAMPNS) {
        timespec ts;
        std::memcpy(&ts, CMSG_DATA(c), sizeof ts);
        out.stamp_s = static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) * 1e-9;
        stamped = true;
      }
    }
    kernel_timestamps_ = stamped;
    if (!stamped) out.stamp_s = host_utc_now_s();
    if (!kernel_filtering_ && !can_frame_passes(options_, out.frame)) {
      ++filtered_;
      continue;
    }
    ++counters_.frames_in;
    if (out.frame.error()) ++counters_.error_frames;
    return 1;
  }
}

CanReadStatus SocketCanBus::read(TimedFrame& out, std::chrono::milliseconds timeout) noexcept {
  const auto deadline = Clock::now() + timeout;
  const int fd = impl_->fd;
  for (;;) {
    const int got = receive(out);
    if (got > 0) return CanReadStatus::Frame;
    if (got == -1) return CanReadStatus::Error;
    if (got == -2) return CanReadStatus::EndOfStream;
    const auto left = deadline - Clock::now();
    if (left <= Clock::duration::zero()) return CanReadStatus::Timeout;
    pollfd p{fd, POLLIN, 0};
    const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(left).count();
    const timespec wait{static_cast<time_t>(ns / 1'000'000'000), static_cast<long>(ns % 1'000'000'000)};
    if (::ppoll(&p, 1, &wait, nullptr) < 0 && errno != EINTR) return fail("poll", errno);
  }
}

bool SocketCanBus::write(const fw::can::Frame& frame) noexcept {
  boost::system::error_code ec;
  const std::size_t n = impl_->socket.send(asio::buffer(&frame, sizeof frame), 0, ec);
  if (!ec && n == sizeof frame) {
    ++counters_.frames_out;
    return true;
  }
  ++counters_.write_failures;
  // ENOBUFS: the interface's tx queue is full (SocketCAN's usual way to say so); EAGAIN: the
  // socket buffer is. Either way the frame is dropped now rather than sent late.
  std::snprintf(message_.data(), message_.size(), "write: %s", ec ? std::strerror(ec.value()) : "short write");
  return false;
}

}  // namespace tnr::drivers
