#pragma once
// CAN frames over a descriptor that carries `struct can_frame` records: a SocketCAN raw socket
// (can://IFACE) or, in tests, one end of a socketpair(AF_UNIX, SOCK_SEQPACKET). Both take the
// same path: a Boost.Asio descriptor owns the handle and writes without blocking; read() waits
// with ppoll() and takes frames with recvmsg() on the native handle, because that is where the
// kernel hands over the receive time (SO_TIMESTAMPNS). On a real socket the kernel applies the
// filters (CAN_RAW_FILTER, CAN_RAW_ERR_FILTER); on any other descriptor read() applies the same
// rule in user space, so tests see what a robot would.
#include <array>
#include <chrono>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>

#include "tnr/drivers/can_bus.hpp"

namespace tnr::drivers {

// Error classes asked for with options.error_frames: everything the driver acts on or reports
// (bus-off, controller state, restarts, no-ack, protocol violations, tx timeouts, transceiver,
// error counters). Lost arbitration and generic bus errors are left out: they are routine or
// come in floods on a noisy bus, and say nothing the classes above do not.
inline constexpr std::uint32_t kCanErrorFrameMask = 0x001 | 0x004 | 0x008 | 0x010 | 0x020 | 0x040 | 0x100 | 0x200;

// The kernel's delivery rule for one socket: a data frame passes when the filter list is empty
// or any filter matches ((can_id & mask) == (id & mask), inverted by CAN_INV_FILTER 0x20000000
// in the filter's id); an error frame passes when error_frames is on and its class is in
// kCanErrorFrameMask.
bool can_frame_passes(const CanBusOptions& options, const fw::can::Frame& frame) noexcept;

class SocketCanBus;

struct SocketCanOpenResult {
  std::unique_ptr<SocketCanBus> bus;  // null on failure
  std::string error;                  // one line: what failed and the OS reason
  bool bad_input = false;             // the interface name itself is unusable
};

class SocketCanBus final : public CanBus {
 public:
  // socket(PF_CAN, SOCK_RAW, CAN_RAW), filters, error frames, kernel timestamps, bind to
  // `interface` ("any" = every CAN interface). Fails with a one-line reason, e.g. when this
  // kernel has no AF_CAN or the interface does not exist.
  static SocketCanOpenResult open_interface(std::string_view interface, const CanBusOptions& options);
  // Takes ownership of `fd` (closed on failure too). Each record must be one 16-byte
  // can_frame: a SOCK_SEQPACKET or SOCK_DGRAM socket, not a byte stream.
  static SocketCanOpenResult from_descriptor(int fd, const CanBusOptions& options, std::string uri = "fd");
  ~SocketCanBus() override;

  // Waits up to `timeout` for a frame that passes the filters. stamp_s = the kernel's receive
  // time (UTC s), or the host clock at read time where the descriptor gives none. A record
  // that is not 16 bytes is counted in counters().malformed and skipped. EndOfStream = the
  // peer closed; Error = the descriptor failed (message()), e.g. the interface went down
  // (ENETDOWN): nothing is latched, so the next read() waits again once the link is back.
  CanReadStatus read(TimedFrame& out, std::chrono::milliseconds timeout) noexcept override;
  // Never blocks: a full transmit queue (EAGAIN, ENOBUFS) or a down bus counts a write failure
  // and returns false, so a control loop keeps its period whatever the bus does.
  bool write(const fw::can::Frame& frame) noexcept override;
  const CanBusCounters& counters() const noexcept override { return counters_; }
  std::string_view message() const noexcept override { return message_.data(); }
  std::string_view uri() const noexcept override { return uri_; }

  int native_handle() const noexcept;
  bool kernel_filtering() const noexcept { return kernel_filtering_; }
  // Whether the last frame carried a kernel timestamp.
  bool kernel_timestamps() const noexcept { return kernel_timestamps_; }
  std::uint64_t filtered() const noexcept { return filtered_; }  // dropped in user space

 private:
  struct Impl;  // the Asio objects stay out of this header

  SocketCanBus(const CanBusOptions& options, std::string uri);
  CanReadStatus fail(const char* what, int error) noexcept;
  // 1: `out` holds a frame; 0: nothing queued; -1: error (message()); -2: the peer closed.
  int receive(TimedFrame& out) noexcept;

  std::unique_ptr<Impl> impl_;
  CanBusOptions options_;
  std::string uri_;
  CanBusCounters counters_;
  bool kernel_filtering_ = false;
  bool kernel_timestamps_ = false;
  std::uint64_t filtered_ = 0;
  alignas(8) std::array<std::uint8_t, 128> control_{};  // recvmsg() control data: the timestamp
  std::array<char, 256> message_{};
};

}  // namespace tnr::drivers
