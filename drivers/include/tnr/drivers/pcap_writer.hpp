#pragma once
// Records lidar packets to a classic pcap file (LINKTYPE_ETHERNET, snaplen 65535, microsecond
// stamps) through libpcap, so tcpdump, Wireshark, VeloView and PcapSource all read it. Each
// packet becomes an Ethernet/IPv4/UDP frame rebuilt from its addresses and ports; the record
// time is the packet's stamp_s. Status returns, no exceptions; no allocation per packet.
#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

#include "tnr/drivers/lidar_packet.hpp"

struct pcap;
struct pcap_dumper;

namespace tnr::drivers {

enum class WriteStatus : std::uint8_t { Ok, Error };

class PcapWriter;

struct PcapWriterOpenResult {
  std::unique_ptr<PcapWriter> writer;  // null on failure
  std::string error;                   // one line: the path and the reason
};

class PcapWriter {
 public:
  // Creates (or truncates) `path` and writes the pcap file header.
  static PcapWriterOpenResult open(const std::string& path);
  ~PcapWriter();  // closes the file if close() was not called (errors then go unreported)
  PcapWriter(const PcapWriter&) = delete;
  PcapWriter& operator=(const PcapWriter&) = delete;

  // Appends one record. Error when the writer is closed, the packet is larger than a data
  // packet, or the stream reported a write error (message() says which).
  WriteStatus write(const LidarPacket& packet) noexcept;
  // Pushes buffered records to the file (a crash then loses nothing written before).
  WriteStatus flush() noexcept;
  // Flushes and closes; later writes fail. Calling it twice is harmless.
  WriteStatus close() noexcept;

  std::uint64_t records() const noexcept { return records_; }
  const std::string& path() const noexcept { return path_; }
  std::string_view message() const noexcept { return message_.data(); }

 private:
  explicit PcapWriter(std::string path) noexcept;
  WriteStatus fail(const char* what) noexcept;

  std::string path_;
  pcap* dead_ = nullptr;  // a "dead" handle: only gives the dumper its link type and snaplen
  pcap_dumper* dumper_ = nullptr;
  std::uint64_t records_ = 0;
  std::array<std::uint8_t, 14 + 20 + 8 + fw::hdl32e::kDataPacketSize> frame_{};
  std::array<char, 256> message_{};
};

}  // namespace tnr::drivers
