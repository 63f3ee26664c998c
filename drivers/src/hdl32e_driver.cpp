#include "tnr/drivers/hdl32e_driver.hpp"

#include <algorithm>

namespace tnr::drivers {
namespace {

// Counts the scans that pass through, so poll() knows when to return, and gives each the mean
// specific force of the position packets since the previous one.
class CountingSink final : public ScanSink {
 public:
  CountingSink(ScanSink& inner, ImuWindow& imu) : inner_(inner), imu_(imu) {}
  void on_scan(fw::Scan& scan) override {
    ++count;
    fw::ScanInfo& info = scan.info();
    info.imu_packets = static_cast<std::uint16_t>(std::min<std::uint32_t>(imu_.packets, 0xFFFF));
    for (int k = 0; k < 3 && imu_.packets > 0; ++k)
      info.specific_force_m_s2[static_cast<std::size_t>(k)] = static_cast<float>(imu_.sum[k] / imu_.packets);
    imu_ = {};
    inner_.on_scan(scan);
  }
  int count = 0;

 private:
  ScanSink& inner_;
  ImuWindow& imu_;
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
  CountingSink counting(sink, imu_);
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
  const fw::hdl32e::ImuVector f = fw::hdl32e::specific_force(parsed);
  imu_.sum[0] += f.x, imu_.sum[1] += f.y, imu_.sum[2] += f.z;
  ++imu_.packets;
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
