#include "tnr/drivers/udp_source.hpp"

#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/types.h>

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/udp.hpp>
#include <cerrno>
#include <cstring>
#include <ctime>
#include <utility>

namespace tnr::drivers {
namespace {

namespace asio = boost::asio;
using asio::ip::udp;
using Clock = std::chrono::steady_clock;

double host_utc_now_s() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) * 1e-9;
}

// Sets an int socket option; returns errno (0 on success).
int set_int_option(int fd, int level, int name, int value) noexcept {
  return ::setsockopt(fd, level, name, &value, sizeof value) == 0 ? 0 : errno;
}

}  // namespace

struct UdpSource::Impl {
  asio::io_context io;  // owns nothing but the sockets: read() polls their native handles
  std::array<udp::socket, 2> sockets{udp::socket(io), udp::socket(io)};
  std::array<std::uint16_t, 2> ports{};
  int count = 0;  // sockets in use: 1 or 2
};

UdpSource::UdpSource(const UdpSourceConfig& config, std::string uri)
    : impl_(std::make_unique<Impl>()), config_(config), uri_(std::move(uri)) {}

UdpSource::~UdpSource() = default;

std::uint16_t UdpSource::data_port() const noexcept { return impl_->ports[kData]; }
std::uint16_t UdpSource::position_port() const noexcept { return impl_->count > 1 ? impl_->ports[kPosition] : 0; }
std::uint64_t UdpSource::kernel_drops() const noexcept {
  return static_cast<std::uint64_t>(drops_[kData]) + drops_[kPosition];
}

UdpOpenResult UdpSource::open(const UdpSourceConfig& config, std::string uri) {
  UdpOpenResult r;
  std::unique_ptr<UdpSource> s(new UdpSource(config, std::move(uri)));
  const auto bind_address = asio::ip::address_v4(config.bind_ip);
  const std::array<std::uint16_t, 2> want{config.data_port, config.position_port};
  const std::array<const char*, 2> names{"data", "position"};
  s->impl_->count = config.listen_position ? 2 : 1;

  for (int i = 0; i < s->impl_->count; ++i) {
    udp::socket& sock = s->impl_->sockets[i];
    boost::system::error_code ec;
    const std::string where = std::string(names[i]) + " socket " + bind_address.to_string() + ":" +
                              std::to_string(want[i]);
    auto failed = [&](const std::string& what, int err) {
      r.error = s->uri_ + ": " + where + ": " + what + ": " + std::strerror(err);
      return std::move(r);
    };
    if (sock.open(udp::v4(), ec)) return failed("open", ec.value());
    if (sock.set_option(asio::socket_base::reuse_address(true), ec)) return failed("SO_REUSEADDR", ec.value());
    const int fd = sock.native_handle();
    // SO_RCVBUFFORCE passes net.core.rmem_max when we may (CAP_NET_ADMIN); else the plain
    // request, which the kernel caps silently: granted_receive_buffer_bytes() tells the truth.
    if (set_int_option(fd, SOL_SOCKET, SO_RCVBUFFORCE, config.receive_buffer_bytes) != 0) {
      if (sock.set_option(asio::socket_base::receive_buffer_size(config.receive_buffer_bytes), ec)) {
        return failed("SO_RCVBUF", ec.value());
      }
    }
    // Kernel receive times, destination addresses and drop counts are extras: without them
    // the source still works (host clock, bound address, no drop count), so errors are ignored.
    set_int_option(fd, SOL_SOCKET, SO_TIMESTAMPNS, 1);
    set_int_option(fd, IPPROTO_IP, IP_PKTINFO, 1);
    set_int_option(fd, SOL_SOCKET, SO_RXQ_OVFL, 1);
    if (sock.bind(udp::endpoint(bind_address, want[i]), ec)) return failed("bind", ec.value());
    if (sock.non_blocking(true, ec)) return failed("non-blocking", ec.value());
    s->impl_->ports[i] = sock.local_endpoint(ec).port();
    if (i == kData) {
      asio::socket_base::receive_buffer_size granted;
      sock.get_option(granted, ec);
      s->granted_receive_buffer_ = ec ? 0 : granted.value();
    }
  }
  r.source = std::move(s);
  return r;
}

ReadStatus UdpSource::fail(const char* what, int error) noexcept {
  std::snprintf(message_.data(), message_.size(), "%s: %s", what, std::strerror(error));
  return ReadStatus::Error;
}

int UdpSource::receive(int socket, LidarPacket& out) noexcept {
  const int fd = impl_->sockets[socket].native_handle();
  const std::size_t expected = socket == kData ? fw::hdl32e::kDataPacketSize : fw::hdl32e::kPositionPacketSize;
  for (;;) {
    sockaddr_in from{};
    iovec iov{out.bytes.data(), out.bytes.size()};
    msghdr msg{};
    msg.msg_name = &from;
    msg.msg_namelen = sizeof from;
    msg.msg_iov = &iov;
    msg.msg_iovlen = 1;
    msg.msg_control = control_.data();
    msg.msg_controllen = control_.size();
    // MSG_TRUNC: the return value is the datagram's real length even when it did not fit,
    // so an oversized datagram is recognised as one instead of passing as a cut-off packet.
    const ssize_t n = ::recvmsg(fd, &msg, MSG_DONTWAIT | MSG_TRUNC);
    if (n < 0) {
      if (errno == EAGAIN || errno == EWOULDBLOCK) return 0;
      if (errno == EINTR) continue;
      fail(socket == kData ? "data socket recvmsg" : "position socket recvmsg", errno);
      return -1;
    }
    ++counters_.frames;
    bool stamped = false;
    out.dest_ip = config_.bind_ip;
    for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
      if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SCM_TIMESTAMPNS) {
        timespec ts;
        std::memcpy(&ts, CMSG_DATA(c), sizeof ts);
        out.stamp_s = static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) * 1e-9;
        stamped = true;
      } else if (c->cmsg_level == IPPROTO_IP && c->cmsg_type == IP_PKTINFO) {
        in_pktinfo info;
        std::memcpy(&info, CMSG_DATA(c), sizeof info);
        out.dest_ip = ntohl(info.ipi_addr.s_addr);  // the header's destination (e.g. broadcast)
      } else if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SO_RXQ_OVFL) {
        std::memcpy(&drops_[socket], CMSG_DATA(c), sizeof(std::uint32_t));
      }
    }
    kernel_timestamps_ = stamped;
    if (!stamped) out.stamp_s = host_utc_now_s();
    const std::uint32_t sender = ntohl(from.sin_addr.s_addr);
    if (config_.sensor_ip != 0 && sender != config_.sensor_ip) {
      ++counters_.foreign_sender;
      continue;
    }
    if (static_cast<std::size_t>(n) != expected) {
      ++counters_.wrong_size;
      continue;
    }
    out.kind = socket == kData ? LidarPacketKind::Data : LidarPacketKind::Position;
    out.source_ip = sender;
    out.source_port = ntohs(from.sin_port);
    out.dest_port = impl_->ports[socket];
    out.size = static_cast<std::uint16_t>(expected);
    if (socket == kData) {
      ++counters_.data_packets;
    } else {
      ++counters_.position_packets;
    }
    return 1;
  }
}

ReadStatus UdpSource::read(LidarPacket& out, std::chrono::milliseconds timeout) noexcept {
  const auto deadline = Clock::now() + timeout;
  const int count = impl_->count;
  for (;;) {
    for (int i = 0; i < count; ++i) {
      if (has_pending_[i]) continue;
      const int got = receive(i, pending_[i]);
      if (got < 0) return ReadStatus::Error;
      has_pending_[i] = got > 0;
    }
    int pick = -1;
    for (int i = 0; i < count; ++i) {
      if (has_pending_[i] && (pick < 0 || pending_[i].stamp_s < pending_[pick].stamp_s)) pick = i;
    }
    if (pick >= 0) {
      out = pending_[pick];
      has_pending_[pick] = false;
      return ReadStatus::Packet;
    }
    const auto left = deadline - Clock::now();
    if (left <= Clock::duration::zero()) return ReadStatus::Timeout;
    pollfd fds[2] = {{impl_->sockets[kData].native_handle(), POLLIN, 0},
                     {count > 1 ? impl_->sockets[kPosition].native_handle() : -1, POLLIN, 0}};
    const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(left).count();
    const timespec wait{static_cast<time_t>(ns / 1'000'000'000), static_cast<long>(ns % 1'000'000'000)};
    if (::ppoll(fds, static_cast<nfds_t>(count), &wait, nullptr) < 0 && errno != EINTR) {
      return fail("poll", errno);
    }
  }
}

}  // namespace tnr::drivers
