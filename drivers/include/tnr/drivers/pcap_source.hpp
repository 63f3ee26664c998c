#pragma once
// Replays the lidar datagrams of a capture file (pcap:// sources). libpcap reads classic pcap
// and pcapng, microsecond and nanosecond; this class unwraps Ethernet (802.1Q / QinQ tags),
// Linux cooked SLL / SLL2, raw IPv4 and BSD loopback frames down to IPv4/UDP, and hands on the
// datagrams to the data and position ports. Every other record is counted, never returned.
#include <array>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "tnr/drivers/lidar_source.hpp"

struct pcap;  // libpcap's pcap_t, kept out of this header

namespace tnr::drivers {

class PcapSource;

struct PcapOpenResult {
  std::unique_ptr<PcapSource> source;  // null on failure
  std::string error;                   // one line: the file and libpcap's reason
  bool bad_input = false;              // the file is at fault (missing, not a capture, odd link type)
};

class PcapSource final : public LidarSource {
 public:
  // Opens a capture file. `uri` is what uri() reports (default: "pcap://" + path).
  static PcapOpenResult open(const std::string& path, const SourceOptions& options, std::string uri = {});
  // Reads a capture held in memory (copied first, so `bytes` may go away): fuzzing and tests.
  static PcapOpenResult open_memory(std::span<const std::uint8_t> bytes, const SourceOptions& options,
                                    std::string uri = "memory");
  ~PcapSource() override;

  // Skips to the next lidar datagram. At replay speed s > 0 it first sleeps until the record
  // is due (first record's time + elapsed record time / s); if that is further off than
  // `timeout` it sleeps `timeout` and returns Timeout, keeping the record for the next call.
  // A truncated last record ends the stream: EndOfStream, counters().truncated, message().
  ReadStatus read(LidarPacket& out, std::chrono::milliseconds timeout) noexcept override;
  const SourceCounters& counters() const noexcept override { return counters_; }
  std::string_view message() const noexcept override { return message_.data(); }
  std::string_view uri() const noexcept override { return uri_; }

  int link_type() const noexcept { return link_type_; }  // libpcap DLT_* value

 private:
  PcapSource(const SourceOptions& options, std::string uri) noexcept;
  static PcapOpenResult finish_open(std::unique_ptr<PcapSource> source, pcap* handle, std::string_view what);
  ReadStatus next_lidar_packet(LidarPacket& out) noexcept;  // no pacing
  ReadStatus end(ReadStatus status) noexcept;
  bool due(std::chrono::milliseconds timeout) noexcept;      // pacing; false = timed out

  pcap* pcap_ = nullptr;
  std::vector<std::uint8_t> memory_;  // open_memory(): the capture's bytes, read through fmemopen
  std::FILE* memory_file_ = nullptr;  // owned by pcap_ once it is open
  SourceOptions options_;
  std::string uri_;
  int link_type_ = 0;
  SourceCounters counters_;
  std::array<char, 384> message_{};  // fixed: writing it at the end of a stream cannot fail

  // Pacing: record time and steady time of the first record.
  bool started_ = false;
  double first_stamp_s_ = 0;
  std::chrono::steady_clock::time_point first_steady_{};
  LidarPacket pending_{};  // a paced packet not yet due
  bool has_pending_ = false;
  bool ended_ = false;
  ReadStatus end_status_ = ReadStatus::EndOfStream;
};

}  // namespace tnr::drivers
