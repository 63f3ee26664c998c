// libFuzzer target: any byte string, cut into datagrams and pushed through the HDL-32E
// decoder and revolution assembler (single, dual and forced return modes) and the position
// packet and NMEA parsers, must not crash or read out of bounds, and the assembler's books
// must balance: every packet is decoded or dropped for one reason, and no scan overflows.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <span>

#include "tnr/drivers/scan_assembler.hpp"
#include "tnr/firmware_iface/hdl32e_position_packet.hpp"
#include "tnr/firmware_iface/nmea.hpp"

namespace {

class CheckingSink final : public tnr::drivers::ScanSink {
 public:
  void on_scan(tnr::fw::Scan& scan) override {
    if (scan.size() > scan.capacity()) std::abort();
    for (std::size_t i = 0; i < scan.size(); ++i)
      if (scan.laser()[i] >= 32 || !(scan.distance()[i] >= 0.0f)) std::abort();
    points += scan.size();
  }
  std::size_t points = 0;
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace hdl = tnr::fw::hdl32e;
  if (size < 1) return 0;
  // The first byte picks the settings; the rest is the stream.
  const std::uint8_t selector = data[0];
  std::span<const std::uint8_t> bytes(data + 1, size - 1);
  tnr::drivers::DecoderSettings d;
  d.min_range_m = 0;
  d.return_mode = static_cast<tnr::drivers::ReturnModeSetting>(selector % 4);
  d.azimuth_interpolation = static_cast<tnr::drivers::AzimuthInterpolation>((selector >> 2) % 3);
  d.firing_timing = (selector & 0x10) ? tnr::drivers::FiringTiming::Paired : tnr::drivers::FiringTiming::Sequential;
  tnr::drivers::AssemblerSettings a;
  a.min_rpm = 20000;  // a small buffer (~2 k points): quick to build per input, and capacity splits happen
  a.max_returns = 1;
  a.cut_azimuth_deg = (selector >> 5) * 45.0;
  a.point_clock = (selector & 0x80) ? tnr::drivers::AssemblerSettings::PointClock::Record
                                    : tnr::drivers::AssemblerSettings::PointClock::Sensor;
  tnr::drivers::ScanAssembler assembler(d, a);
  CheckingSink sink;
  double stamp = 0;
  std::size_t pushed = 0;
  // Whole data packets, then whatever is left as a short (wrong-size) one.
  while (!bytes.empty()) {
    const std::size_t n = bytes.size() >= hdl::kDataPacketSize ? hdl::kDataPacketSize : bytes.size();
    assembler.push(bytes.first(n), stamp, sink);
    ++pushed;
    stamp += 0.000553;
    hdl::PositionPacket pos;
    if (n >= hdl::kPositionPacketSize &&
        hdl::parse_position_packet(bytes.first(hdl::kPositionPacketSize), pos) == hdl::PositionPacketStatus::Ok) {
      tnr::fw::nmea::Gprmc rmc;
      (void)tnr::fw::nmea::parse_gprmc(pos.sentence(), rmc);
    }
    bytes = bytes.subspan(n);
  }
  assembler.flush(sink);
  const auto& c = assembler.counters();
  if (c.packets != pushed || c.decoded_packets + c.dropped() != c.packets || c.points != sink.points) std::abort();
  return 0;
}
