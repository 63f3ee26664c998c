#pragma once
// Revolution assembly: data packets in, whole scans out.
//
// A new scan starts at the first firing sequence whose azimuth passes the cut angle (default
// 0 deg, as VeloView frames), so a packet that spans the cut is split between its blocks and
// no point is lost or duplicated. Lost packets are found from the sensor's timestamp step
// (expected 552.96 us per single-return packet, 276.48 us in dual mode) and the azimuth step,
// and counted in the scan they fall into. A long silence or a clock jump ends the scan (Gap);
// a full buffer ends it too (Capacity), and the points go on into the next scan.
//
// Memory: the scan buffer is allocated once, at construction, from the capacity; push() never
// allocates. Completed scans are handed to a ScanSink by reference; a sink may swap() the
// buffer with one of its own of the same capacity to keep it without copying.
#include <cstddef>
#include <cstdint>
#include <span>

#include "tnr/drivers/hdl32e_decoder.hpp"
#include "tnr/drivers/sensor_clock.hpp"
#include "tnr/firmware_iface/scan.hpp"

namespace tnr::drivers {

struct AssemblerSettings {
  double cut_azimuth_deg = 0.0;
  // The slowest rotation the buffer must hold a revolution of (the HDL-32E turns at 5-20 Hz).
  double min_rpm = 300.0;
  // 2 sizes the buffer for dual-return mode (up to 64 points per firing sequence).
  int max_returns = 2;
  // A silence longer than this (sensor clock) ends the current scan instead of joining across it.
  double max_gap_s = 0.1;
  // Which clock times the points: `Sensor` (default) maps the sensor's microsecond stamps onto
  // the record clock (SensorClock); `Record` takes each packet's record stamp as it is.
  enum class PointClock : std::uint8_t { Sensor, Record } point_clock = PointClock::Sensor;
};

// Points one scan can hold for these settings (a revolution at min_rpm, plus 2 % margin).
std::size_t scan_capacity_for(const AssemblerSettings& s);

class ScanSink {
 public:
  virtual ~ScanSink() = default;
  virtual void on_scan(fw::Scan& scan) = 0;
};

struct AssemblerCounters {
  std::uint64_t packets = 0;             // data packets offered
  std::uint64_t decoded_packets = 0;     // of which decoded
  std::uint64_t wrong_size = 0;          // dropped: not 1206 bytes
  std::uint64_t bad_block_flag = 0;      // dropped: a block flag other than 0xEEFF
  std::uint64_t unknown_return_mode = 0; // dropped: return-mode byte unknown (return_mode: auto)
  std::uint64_t wrong_product = 0;       // dropped: another sensor's packet
  std::uint64_t gaps = 0;                // discontinuities from lost packets
  std::uint64_t lost_packets = 0;        // estimated packets missing
  std::uint64_t clock_jumps = 0;         // long silences or sensor clock going backwards
  std::uint64_t scans = 0;               // scans handed out
  std::uint64_t complete_scans = 0;      // of which whole revolutions (cut to cut)
  std::uint64_t points = 0;              // points handed out in scans
  std::uint64_t dropped() const noexcept { return wrong_size + bad_block_flag + unknown_return_mode + wrong_product; }
};

class ScanAssembler {
 public:
  ScanAssembler(const DecoderSettings& decoder, const AssemblerSettings& settings);

  // Decodes one data packet payload received at `stamp_s` (record clock) and hands every scan
  // it completes to `sink`. A packet that cannot be decoded is dropped whole and counted.
  DecodeStatus push(std::span<const std::uint8_t> payload, double stamp_s, ScanSink& sink) noexcept;
  // End of stream: hands out the open scan, if it has points.
  void flush(ScanSink& sink) noexcept;

  const AssemblerCounters& counters() const noexcept { return counters_; }
  const Hdl32eDecoder::Counters& decoder_counters() const noexcept { return decoder_.counters(); }
  const AssemblerSettings& settings() const noexcept { return settings_; }
  std::size_t capacity() const noexcept { return scan_.capacity(); }
  std::size_t footprint_bytes() const noexcept { return scan_.footprint_bytes() + sizeof(*this); }

 private:
  void close(fw::ScanEnd why, ScanSink& sink) noexcept;
  void begin_sequence(const PreparedPacket& pkt, int seq) noexcept;

  Hdl32eDecoder decoder_;
  AssemblerSettings settings_;
  fw::Scan scan_;
  PreparedPacket prepared_;
  SensorClock clock_;
  std::uint16_t cut_ = 0;  // 0.01 deg
  std::uint64_t next_sequence_ = 0;
  // The previous firing sequence and packet, to find the cut and gaps across packets.
  bool have_previous_ = false;
  std::uint16_t previous_azimuth_ = 0;
  int previous_position_ = 0;  // turn_position() of the previous sequence
  std::uint32_t previous_timestamp_us_ = 0;
  std::uint8_t previous_mode_ = 0;
  float last_step_ = 0;
  bool next_starts_at_cut_ = false;
  bool open_ = false;  // a scan has begun (it may hold no points yet)
  std::uint32_t pending_gaps_ = 0, pending_lost_ = 0;  // seen before the current scan's first point
  AssemblerCounters counters_;
};

}  // namespace tnr::drivers
