#pragma once
// Live HDL-32E packets over UDP (udp:// sources). Two Boost.Asio sockets, one on the data
// port and one on the position port; read() waits on both with one poll and takes datagrams
// with recvmsg() on the native handles, because that is where the kernel hands over what a
// live sensor needs: the receive time (SO_TIMESTAMPNS), the destination address (IP_PKTINFO)
// and the count of datagrams it dropped for a full buffer (SO_RXQ_OVFL).
#include <array>
#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

#include "tnr/drivers/lidar_source.hpp"

namespace tnr::drivers {

struct UdpSourceConfig {
  std::uint32_t sensor_ip = 0;  // host byte order: the only sender accepted; 0 = any sender
  // Host byte order. 0 = all interfaces: needed to receive the sensor's broadcasts to
  // 255.255.255.255 (a socket bound to a unicast address does not get them on Linux).
  std::uint32_t bind_ip = 0;
  std::uint16_t data_port = fw::hdl32e::kDataPort;          // 0 = a free port (tests); see data_port()
  std::uint16_t position_port = fw::hdl32e::kPositionPort;  // 0 = a free port
  bool listen_position = true;                              // false: no position socket at all
  int receive_buffer_bytes = 8 * 1024 * 1024;               // SO_RCVBUF request, per socket
};

class UdpSource;

struct UdpOpenResult {
  std::unique_ptr<UdpSource> source;  // null on failure
  std::string error;                  // one line: which socket, which address, the OS reason
};

class UdpSource final : public LidarSource {
 public:
  // Opens and binds the sockets (SO_REUSEADDR, so a second recorder or a restart can bind
  // while an old socket lingers). `uri` is what uri() reports.
  static UdpOpenResult open(const UdpSourceConfig& config, std::string uri);
  ~UdpSource() override;

  // Waits up to `timeout` for a datagram on either socket. When both sockets hold one, the
  // earlier kernel receive time goes first, so the merged stream stays in arrival order.
  // Foreign senders and wrong sizes are counted and skipped; Timeout = the sensor is silent.
  // stamp_s = kernel receive time, UTC seconds (host clock at read time if the kernel gave none).
  ReadStatus read(LidarPacket& out, std::chrono::milliseconds timeout) noexcept override;
  const SourceCounters& counters() const noexcept override { return counters_; }
  std::string_view message() const noexcept override { return message_.data(); }
  std::string_view uri() const noexcept override { return uri_; }

  std::uint16_t data_port() const noexcept;      // as bound
  std::uint16_t position_port() const noexcept;  // as bound; 0 when not listening
  // SO_RCVBUF as getsockopt reports it for the data socket. Linux caps a request at
  // net.core.rmem_max unless the process has CAP_NET_ADMIN (SO_RCVBUFFORCE is tried first),
  // and most kernels report twice the request when granted (half is bookkeeping).
  int granted_receive_buffer_bytes() const noexcept { return granted_receive_buffer_; }
  int requested_receive_buffer_bytes() const noexcept { return config_.receive_buffer_bytes; }
  // Datagrams the kernel dropped because a receive buffer was full, both sockets together.
  std::uint64_t kernel_drops() const noexcept;
  // Whether the last datagram carried a kernel timestamp.
  bool kernel_timestamps() const noexcept { return kernel_timestamps_; }

 private:
  struct Impl;  // the Asio objects stay out of this header
  static constexpr int kData = 0, kPosition = 1;

  UdpSource(const UdpSourceConfig& config, std::string uri);
  // 1: `out` holds an accepted datagram; 0: nothing queued; -1: socket error (message()).
  int receive(int socket, LidarPacket& out) noexcept;
  ReadStatus fail(const char* what, int error) noexcept;

  std::unique_ptr<Impl> impl_;
  UdpSourceConfig config_;
  std::string uri_;
  SourceCounters counters_;
  int granted_receive_buffer_ = 0;
  bool kernel_timestamps_ = false;
  std::array<std::uint32_t, 2> drops_{};  // SO_RXQ_OVFL: cumulative per socket
  std::array<LidarPacket, 2> pending_{};   // one received-but-undelivered datagram per socket
  std::array<bool, 2> has_pending_{};
  // recvmsg() control data: timestamp + packet info + drop counter, aligned for cmsghdr.
  alignas(8) std::array<std::uint8_t, 256> control_{};
  std::array<char, 256> message_{};
};

}  // namespace tnr::drivers
