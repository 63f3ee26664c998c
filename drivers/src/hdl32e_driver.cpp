#include "tnr/drivers/hdl32e_driver.hpp"

namespace tnr::drivers {
namespace {

// Counts the scans that pass through, so poll() knows when to return.
class CountingSink final : public ScanSink {
 public:
  explicit CountingSink(ScanSink& inner) : inner_(inner) {}
  void on_scan(fw::Scan& scan) override {
    ++count;
    inner_.on_scan(scan);
  }
  int count = 0;

 private:
  ScanSink& inner_;
};

}  // namespace

const char* to_string(DriverStep s) noexcept {
  switch (s) {
    case DriverStep::Scans: return "scans";
    case DriverStep::EndOfStream: return "end of stream";
    case DriverStep::Silent: return "sensor silent";
    case DriverStep::Error: return "source error";
  }
  return "unknown";
}

Hdl32eDriver::Hdl32eDriver(LidarSource& source, const DecoderSettings& decoder, const AssemblerSettings& assembler)
    : source_(source), assembler_(decoder, assembler) {}

DriverStep Hdl32eDriver::poll(ScanSink& sink, std::chrono::milliseconds silence_timeout) noexcept {
  CountingSink counting(sink);
  for (;;) {
    switch (source_.read(packet_, silence_timeout)) {
      case ReadStatus::Packet:
        if (packet_.kind == LidarPacketKind::Data) {
          assembler_.push(packet_.payload(), packet_.stamp_s, counting);
          if (counting.count > 0) return DriverStep::Scans;
        } else {
          on_position(packet_);
        }
        break;
      case ReadStatus::EndOfStream:
        assembler_.flush(counting);
        return DriverStep::EndOfStream;
      case ReadStatus::Timeout:
        ++silences_;
        return DriverStep::Silent;
      case ReadStatus::Error:
        assembler_.flush(counting);
        return DriverStep::Error;
    }
  }
}

void Hdl32eDriver::on_position(const LidarPacket& packet) noexcept {
  fw::hdl32e::PositionPacket parsed;
  if (fw::hdl32e::parse_position_packet(packet.payload(), parsed) != fw::hdl32e::PositionPacketStatus::Ok) return;
  ++position_.packets;
  position_.have_packet = true;
  position_.stamp_s = packet.stamp_s;
  position_.latest = parsed;
  const std::string_view sentence = parsed.sentence();
  if (sentence.empty()) return;
  fw::nmea::Gprmc rmc;
  if (fw::nmea::parse_gprmc(sentence, rmc) == fw::nmea::Status::Ok) {
    ++position_.nmea_ok;
    position_.gprmc = rmc;
    position_.have_fix = rmc.valid_fix;
  } else {
    ++position_.nmea_invalid;
  }
}

}  // namespace tnr::drivers
