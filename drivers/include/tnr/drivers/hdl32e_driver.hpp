#pragma once
// The HDL-32E driver: a packet source (transport) feeding the decoder and revolution
// assembler, plus the position packets' GPS/IMU state. Transport, decoding and this
// wrapper are kept apart (nebula style); the driver owns no thread, the caller pumps it.
#include <chrono>
#include <cstdint>

#include "tnr/drivers/lidar_source.hpp"
#include "tnr/drivers/scan_assembler.hpp"
#include "tnr/firmware_iface/hdl32e_position_packet.hpp"
#include "tnr/firmware_iface/nmea.hpp"

namespace tnr::drivers {

enum class DriverStep : std::uint8_t {
  Scans,        // the sink received one or more scans
  EndOfStream,  // the source ended; the open scan was flushed to the sink
  Silent,       // no packet within the silence timeout: the sensor is silent
  Error,        // the source failed (source().message())
};
const char* to_string(DriverStep s) noexcept;

struct PositionState {
  std::uint64_t packets = 0;       // position packets parsed
  std::uint64_t nmea_ok = 0;       // of which a valid $GPRMC sentence
  std::uint64_t nmea_invalid = 0;  // a sentence that failed to parse (checksum, format)
  bool have_packet = false;
  double stamp_s = 0;              // record time of the latest position packet
  fw::hdl32e::PositionPacket latest{};
  bool have_fix = false;           // latest valid GPRMC, if any
  fw::nmea::Gprmc gprmc{};
};

// The position packets' specific force summed since the last scan left the driver.
struct ImuWindow {
  double sum[3] = {0, 0, 0};
  std::uint32_t packets = 0;
};

class Hdl32eDriver {
 public:
  Hdl32eDriver(LidarSource& source, const DecoderSettings& decoder, const AssemblerSettings& assembler);

  // Pumps packets until at least one scan reached `sink`, the stream ends, the source fails,
  // or nothing arrived for `silence_timeout`. Never allocates, never throws.
  DriverStep poll(ScanSink& sink, std::chrono::milliseconds silence_timeout) noexcept;

  const LidarSource& source() const noexcept { return source_; }
  const ScanAssembler& assembler() const noexcept { return assembler_; }
  const PositionState& position() const noexcept { return position_; }
  std::size_t scan_capacity() const noexcept { return assembler_.capacity(); }
  std::uint64_t silences() const noexcept { return silences_; }

 private:
  void on_position(const LidarPacket& packet) noexcept;

  LidarSource& source_;
  ScanAssembler assembler_;
  LidarPacket packet_;
  PositionState position_;
  ImuWindow imu_;
  std::uint64_t silences_ = 0;
};

}  // namespace tnr::drivers
