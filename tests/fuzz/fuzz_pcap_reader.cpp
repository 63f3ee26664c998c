// libFuzzer target: any byte string, read as a capture through PcapSource until the stream
// ends, must not crash, hang or read out of bounds (run it under ASan/UBSan), and every
// delivered packet must be a well-formed lidar datagram.
//   clang++ -std=c++20 -fsanitize=fuzzer,address,undefined ... -lpcap
//   ./fuzz_pcap_reader -max_len=65536 corpus/   (seed corpus: tests/data/**/*.pcap)
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <span>

#include "tnr/drivers/pcap_source.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace tnr::drivers;
  PcapOpenResult opened = PcapSource::open_memory(std::span<const std::uint8_t>(data, size), SourceOptions{});
  if (!opened.source) return 0;  // refused with a reason: fine
  PcapSource& source = *opened.source;
  LidarPacket packet;
  std::uint64_t delivered = 0;
  while (source.read(packet, std::chrono::milliseconds(0)) == ReadStatus::Packet) {
    const bool well_formed = (packet.kind == LidarPacketKind::Data && packet.size == 1206) ||
                             (packet.kind == LidarPacketKind::Position && packet.size == 512);
    if (!well_formed) std::abort();
    ++delivered;
  }
  const SourceCounters& c = source.counters();
  // Every record is in exactly one bucket, and the buckets add up to the records read.
  if (c.data_packets + c.position_packets != delivered ||
      c.frames != c.data_packets + c.position_packets + c.wrong_size + c.ignored + c.snapped) {
    std::abort();
  }
  return 0;
}
