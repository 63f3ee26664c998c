#pragma once
// One interface for every lidar packet source: live UDP (udp://) and capture replay (pcap://).
// read() copies the next lidar datagram into caller memory and returns a status; it does
// not throw and does not allocate. Traffic that is not a lidar datagram is counted, not returned.
#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

#include "tnr/drivers/lidar_packet.hpp"

namespace tnr::drivers {

enum class ReadStatus : std::uint8_t {
  Packet,       // `out` holds a lidar datagram
  EndOfStream,  // the capture ended (see SourceCounters::truncated and message())
  Timeout,      // nothing arrived within the timeout (live sources): the sensor is silent
  Error,        // the source failed (see message())
};
const char* to_string(ReadStatus s) noexcept;

struct SourceCounters {
  std::uint64_t frames = 0;            // records read from a capture / datagrams received live
  std::uint64_t data_packets = 0;      // delivered, port 2368 and 1206 bytes
  std::uint64_t position_packets = 0;  // delivered, port 8308 and 512 bytes
  std::uint64_t wrong_size = 0;        // on a lidar port but of the wrong size: dropped whole
  std::uint64_t ignored = 0;           // other traffic (not IPv4/UDP, other ports, fragments, ...)
  std::uint64_t foreign_sender = 0;    // live: from an address other than the configured sensor
  std::uint64_t snapped = 0;           // capture records cut short by the snap length (dropped)
  bool truncated = false;              // the capture's last record was cut off
};

// How a capture is replayed. speed 0 = as fast as possible; 1 = at the recorded pace; N = N x.
struct ReplayOptions {
  double speed = 0;
};

struct SourceOptions {
  ReplayOptions replay;
  std::uint16_t data_port = fw::hdl32e::kDataPort;
  std::uint16_t position_port = fw::hdl32e::kPositionPort;
  // Live: the socket's receive buffer (SO_RCVBUF). The HDL-32E sends ~2.2 MB/s; 8 MiB absorbs
  // ~3.5 s of packets while the perception thread is busy.
  int receive_buffer_bytes = 8 * 1024 * 1024;
};

class LidarSource {
 public:
  virtual ~LidarSource() = default;
  LidarSource() = default;
  LidarSource(const LidarSource&) = delete;
  LidarSource& operator=(const LidarSource&) = delete;

  virtual ReadStatus read(LidarPacket& out, std::chrono::milliseconds timeout) noexcept = 0;
  virtual const SourceCounters& counters() const noexcept = 0;
  // Why the stream ended or failed; empty while all is well.
  virtual std::string_view message() const noexcept = 0;
  // The URI this source was opened from.
  virtual std::string_view uri() const noexcept = 0;
};

struct OpenResult {
  std::unique_ptr<LidarSource> source;  // null on failure
  std::string error;                    // one line: why it could not be opened
  bool bad_input = false;               // the URI or file is at fault (exit 2) rather than the system (exit 1)
};

// Opens `udp://SENSOR_ADDR:PORT[?bind=ADDR&position_port=N]`, `pcap://FILE`, or a bare FILE (a capture).
OpenResult open_lidar_source(std::string_view uri, const SourceOptions& options);

}  // namespace tnr::drivers
