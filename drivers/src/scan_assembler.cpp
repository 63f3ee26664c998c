#include "tnr/drivers/scan_assembler.hpp"

#include <algorithm>
#include <cmath>

namespace tnr::drivers {
namespace hdl = fw::hdl32e;
namespace {

constexpr std::uint32_t kHalfHourUs = hdl::kMicrosecondsPerHour / 2;
constexpr int kHalfTurn = 18000;
constexpr double kSequencesPerSecond = 1e6 / hdl::kBlockPeriodUs;  // 21701: firings of all 32 lasers per second
// A packet-to-packet timestamp step beyond 1.5 periods means at least one packet is missing.
constexpr double kLostPacketFactor = 1.5;
// An azimuth step beyond this many sequence steps (with timestamps that look continuous)
// is a gap too: some firmware stamps packets coarsely.
constexpr float kAzimuthGapFactor = 3.0f;
constexpr float kMinAzimuthGap = 50.0f;  // 0.5 deg

int azimuth_delta(int from, int to) noexcept { return (to - from + 36000) % 36000; }

// Position on the turn for the cut test, in half-units (0.005 deg). The encoder's 36000 is the
// full turn about to wrap: it belongs to the revolution that is ending, just before 0 (so a
// block at 36000 stays in the old scan, as VeloView frames it), while for geometry it is 0 deg.
int turn_position(std::uint16_t raw) noexcept { return raw >= 36000 ? 71999 : 2 * raw; }
int turn_delta(int from, int to) noexcept { return (to - from + 72000) % 72000; }

}  // namespace

std::size_t scan_capacity_for(const AssemblerSettings& s) {
  const double sequences = kSequencesPerSecond * 60.0 / std::max(s.min_rpm, 1.0);
  const double points = sequences * 32.0 * std::max(s.max_returns, 1) * 1.02;
  return static_cast<std::size_t>(std::ceil(points));
}

ScanAssembler::ScanAssembler(const DecoderSettings& decoder, const AssemblerSettings& settings)
    : decoder_(decoder), settings_(settings), scan_(scan_capacity_for(settings)) {
  double cut = std::fmod(settings_.cut_azimuth_deg, 360.0);
  if (cut < 0) cut += 360.0;
  cut_ = static_cast<std::uint16_t>(std::lround(cut * 100.0) % 36000);
}

DecodeStatus ScanAssembler::push(std::span<const std::uint8_t> payload, double stamp_s, ScanSink& sink) noexcept {
  ++counters_.packets;
  const DecodeStatus status = decoder_.prepare(payload, stamp_s, last_step_, prepared_);
  switch (status) {
    case DecodeStatus::Ok: break;
    case DecodeStatus::WrongSize: ++counters_.wrong_size; return status;
    case DecodeStatus::BadBlockFlag: ++counters_.bad_block_flag; return status;
    case DecodeStatus::UnknownReturnMode: ++counters_.unknown_return_mode; return status;
    case DecodeStatus::WrongProduct: ++counters_.wrong_product; return status;
  }
  ++counters_.decoded_packets;
  if (settings_.point_clock == AssemblerSettings::PointClock::Sensor) {
    // Only packets that decoded move the clock: a corrupt one must not re-anchor it.
    const double shift = clock_.map(prepared_.timestamp_us, stamp_s) - stamp_s;
    prepared_.stamp_s += shift;
    for (double& t : prepared_.time_s) t += shift;
  }
  const PreparedPacket& pkt = prepared_;
  const int n = pkt.sequences;

  if (have_previous_) {
    const double period_us = n * hdl::kBlockPeriodUs;
    const std::uint32_t dt_us =
        (pkt.timestamp_us + hdl::kMicrosecondsPerHour - previous_timestamp_us_) % hdl::kMicrosecondsPerHour;
    if (pkt.return_mode_byte != previous_mode_) {
      // Dual and single return differ in firing layout: never mix them in one scan.
      if (open_) close(fw::ScanEnd::ModeChange, sink);
      have_previous_ = false;
    } else if (dt_us > kHalfHourUs || dt_us * 1e-6 > settings_.max_gap_s) {
      // The clock went backwards (replay restarted, sensor reset) or the sensor was silent.
      ++counters_.clock_jumps;
      if (open_) close(fw::ScanEnd::Gap, sink);
      have_previous_ = false;
    } else if (dt_us > kLostPacketFactor * period_us) {
      const auto lost = static_cast<std::uint32_t>(std::lround(dt_us / period_us) - 1);
      ++pending_gaps_;
      pending_lost_ += lost;
    } else {
      const float typical = pkt.azimuth_step[0];
      const int step = azimuth_delta(previous_azimuth_, pkt.azimuth[0]);
      if (typical > 0 && step < kHalfTurn && static_cast<float>(step) > std::max(kAzimuthGapFactor * typical, kMinAzimuthGap)) {
        const float per_packet = typical * static_cast<float>(n);
        ++pending_gaps_;
        pending_lost_ += static_cast<std::uint32_t>(std::max(1L, std::lround((static_cast<float>(step) - typical) / per_packet)));
      }
    }
  }
  if (!have_previous_) next_starts_at_cut_ = false;

  bool counted = false;
  for (int s = 0; s < n; ++s) {
    const std::uint16_t az = pkt.azimuth[static_cast<std::size_t>(s)];
    const int position = turn_position(pkt.raw_azimuth[static_cast<std::size_t>(s)]);
    if (have_previous_) {
      const int step = turn_delta(previous_position_, position);
      if (step > 0 && step < 2 * kHalfTurn && turn_delta(2 * cut_, position) < step) {
        if (open_) close(fw::ScanEnd::Cut, sink);
        next_starts_at_cut_ = true;
        counted = false;
      }
    }
    begin_sequence(pkt, s);
    if (!counted) {
      ++scan_.info().packets;
      counted = true;
    }
    int j = 0;
    while ((j = decoder_.emit(pkt, s, j, scan_)) < 32) {
      close(fw::ScanEnd::Capacity, sink);  // the rest of the sequence goes on in the next scan
      next_starts_at_cut_ = false;
      begin_sequence(pkt, s);
      ++scan_.info().packets;
    }
    scan_.info().last_azimuth = az;
    previous_azimuth_ = az;
    previous_position_ = position;
    have_previous_ = true;
  }
  previous_timestamp_us_ = pkt.timestamp_us;
  previous_mode_ = pkt.return_mode_byte;
  last_step_ = pkt.azimuth_step[static_cast<std::size_t>(n - 1)];
  return status;
}

void ScanAssembler::begin_sequence(const PreparedPacket& pkt, int seq) noexcept {
  if (!open_) {
    open_ = true;
    fw::ScanInfo& info = scan_.info();
    info.sequence = next_sequence_++;
    info.starts_at_cut = next_starts_at_cut_;
    info.first_azimuth = pkt.azimuth[static_cast<std::size_t>(seq)];
    info.return_mode = pkt.return_mode_byte;
    info.start_time_s = info.end_time_s = pkt.time_s[static_cast<std::size_t>(seq)];
    next_starts_at_cut_ = false;
  }
  scan_.info().gaps += pending_gaps_;
  scan_.info().lost_packets += pending_lost_;
  counters_.gaps += pending_gaps_;
  counters_.lost_packets += pending_lost_;
  pending_gaps_ = pending_lost_ = 0;
}

void ScanAssembler::close(fw::ScanEnd why, ScanSink& sink) noexcept {
  if (!open_) return;
  scan_.info().end = why;
  ++counters_.scans;
  if (scan_.info().complete()) ++counters_.complete_scans;
  counters_.points += scan_.size();
  sink.on_scan(scan_);
  scan_.clear();
  open_ = false;
}

void ScanAssembler::flush(ScanSink& sink) noexcept {
  close(fw::ScanEnd::EndOfStream, sink);
  have_previous_ = false;
  next_starts_at_cut_ = false;
}

}  // namespace tnr::drivers
