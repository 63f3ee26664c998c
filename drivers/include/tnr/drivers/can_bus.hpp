#pragma once
// One interface for every CAN frame source and sink: a SocketCAN raw socket (can://IFACE),
// any descriptor carrying `struct can_frame` records (a socketpair in tests), and a can-utils
// log replay (candump://FILE, read-only). read() copies the next frame into caller memory
// with its receive time; neither call throws or allocates. Error frames (CAN_ERR_FLAG) are
// passed up like any frame: fw::can::decode_error_frame() says what they mean.
#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "tnr/firmware_iface/can_frame.hpp"

namespace tnr::drivers {

struct TimedFrame {
  fw::can::Frame frame;
  double stamp_s = 0;  // receive time (kernel timestamp, UTC s) or the log's time
};

enum class CanReadStatus : std::uint8_t {
  Frame,        // `out` holds a frame
  Timeout,      // nothing within the timeout
  EndOfStream,  // a log ended, or the peer closed the descriptor
  Error,        // the descriptor failed (message())
};
const char* to_string(CanReadStatus s) noexcept;

struct CanBusCounters {
  std::uint64_t frames_in = 0;
  std::uint64_t frames_out = 0;
  std::uint64_t error_frames = 0;    // of frames_in
  std::uint64_t write_failures = 0;  // frames not sent (buffer full, bus down)
  std::uint64_t malformed = 0;       // log lines that did not parse (reported with line numbers)
};

class CanBus {
 public:
  virtual ~CanBus() = default;
  CanBus() = default;
  CanBus(const CanBus&) = delete;
  CanBus& operator=(const CanBus&) = delete;

  virtual CanReadStatus read(TimedFrame& out, std::chrono::milliseconds timeout) noexcept = 0;
  // False when the frame was not sent; read-only buses (log replay) always refuse.
  virtual bool write(const fw::can::Frame& frame) noexcept = 0;
  virtual const CanBusCounters& counters() const noexcept = 0;
  virtual std::string_view message() const noexcept = 0;  // the last problem, or empty
  virtual std::string_view uri() const noexcept = 0;
  // A log's first few malformed lines, each with its number and reason ("line 7: ...; line 9:
  // ..."), or empty: counters().malformed counts them all.
  virtual std::string_view first_malformed() const noexcept { return {}; }
};

struct CanBusOptions {
  // Only these ids are delivered (kernel filters on a socket, the same check on a log); an
  // empty list delivers everything. Each entry: id | flags, mask.
  struct Filter {
    std::uint32_t id, mask;
  };
  std::vector<Filter> filters;
  bool error_frames = true;  // ask the kernel for bus-off, error-passive and restart reports
  double replay_speed = 0;   // candump://: 0 = as fast as possible, 1 = logged pace
};

struct CanOpenResult {
  std::unique_ptr<CanBus> bus;  // null on failure
  std::string error;            // one line: why
  bool bad_input = false;       // the URI or file is at fault (exit 2)
};

// can://IFACE (SocketCAN raw socket), candump://FILE (log replay), slcan+udp://HOST:PORT (the
// A300 MCU's slcan-over-UDP bridge of its motor bus: slcan_udp_bus.hpp).
CanOpenResult open_can_bus(std::string_view uri, const CanBusOptions& options);

}  // namespace tnr::drivers
