#pragma once
// HDL-32E data packet -> points. Decoding is split from assembly (nebula style): the decoder
// validates one packet and turns its firing sequences into points; ScanAssembler decides
// which scan each firing sequence belongs to.
//
// A firing sequence is the 32 lasers fired once: one block in single-return modes, a pair of
// blocks (even = last, odd = strongest) in dual mode.
//
// Per-point time. The sources disagree (docs/protocols.md 1.4), so both choices are settings:
//  - firing order: `Sequential` (default): laser j fires at 1.152 us x j, one laser at a time,
//    as the HDL-32E manual (App. E: 46.08 b + 1.152 j) and velodyne_decoder say. `Paired`
//    (1.152 x floor(j/2)) is what ros-drivers and foxglove do; it is the VLP-32C's pairing and
//    does not fit the 32E, whose lasers fire one by one.
//  - packet stamp: `LastFiring` (default): the manual says the timestamp is taken at the end of
//    packet creation, so firing (b, j) happened 542.592 - 46.08 b - 1.152 j us before it.
//    `FirstFiring` is velodyne_decoder's reading (the stamp is the first firing).
//  The packet's stamp is its record time (pcap record / host receive time), so point times are
//  on the capture's record clock.
//
// Azimuth inside a sequence. The block carries one azimuth; the lasers fire over 35.7 us while
// the head turns, so each firing's azimuth is interpolated by its time offset towards the next
// sequence: `Exact` (default, floating point), `Rounded` (to 0.01 deg, as VeloView does, for
// comparing with its output), or `None` (every laser at the block azimuth, as ros-drivers).
#include <array>
#include <cstdint>
#include <span>

#include "tnr/drivers/hdl32e_calibration.hpp"
#include "tnr/firmware_iface/hdl32e_data_packet.hpp"
#include "tnr/firmware_iface/scan.hpp"

namespace tnr::drivers {

enum class FiringTiming : std::uint8_t { Sequential, Paired };
enum class PacketStamp : std::uint8_t { LastFiring, FirstFiring };
enum class AzimuthInterpolation : std::uint8_t { Exact, Rounded, None };
enum class ReturnModeSetting : std::uint8_t { Auto, Strongest, Last, Dual };

struct DecoderSettings {
  Hdl32eCalibration calibration = Hdl32eCalibration::nominal();
  double min_range_m = 0.4;  // returns closer than this are dropped (0 keeps every non-zero return)
  double max_range_m = 130.0;
  FiringTiming firing_timing = FiringTiming::Sequential;
  PacketStamp packet_stamp = PacketStamp::LastFiring;
  AzimuthInterpolation azimuth_interpolation = AzimuthInterpolation::Exact;
  ReturnModeSetting return_mode = ReturnModeSetting::Auto;  // Auto: trust the packet's byte
};

enum class DecodeStatus : std::uint8_t {
  Ok,
  WrongSize,          // not 1206 bytes
  BadBlockFlag,       // a block flag other than 0xEEFF: dropped whole
  UnknownReturnMode,  // return_mode Auto and the byte is not 0x37/0x38/0x39
  WrongProduct,       // the product byte names another sensor (0x21 and legacy 0x00 are accepted)
};
const char* to_string(DecodeStatus s) noexcept;

// A validated packet, ready to emit its firing sequences.
struct PreparedPacket {
  const std::uint8_t* bytes = nullptr;  // the 1206 wire bytes (not owned)
  double stamp_s = 0;
  std::uint32_t timestamp_us = 0;
  fw::hdl32e::ReturnMode mode = fw::hdl32e::ReturnMode::Strongest;
  std::uint8_t return_mode_byte = 0;
  int sequences = 0;                      // 12, or 6 in dual mode
  std::array<std::uint16_t, 12> azimuth{};  // per sequence, 0..35999 (36000 folded to 0)
  std::array<std::uint16_t, 12> raw_azimuth{};  // as sent (real captures hold 36000)
  std::array<float, 12> azimuth_step{};     // 0.01 deg from this sequence to the next
  std::array<double, 12> time_s{};          // time of the sequence's first firing

  int blocks_per_sequence() const noexcept { return mode == fw::hdl32e::ReturnMode::Dual ? 2 : 1; }
};

class Hdl32eDecoder {
 public:
  explicit Hdl32eDecoder(const DecoderSettings& settings);

  // Validates the bytes and computes each sequence's azimuth, step and time. `last_step` is
  // the azimuth step seen before (used when this packet gives no valid step of its own).
  DecodeStatus prepare(std::span<const std::uint8_t> bytes, double stamp_s, float last_step,
                       PreparedPacket& out) const noexcept;

  // Appends the points of sequence `seq`, lasers from `first_laser` on, to `scan`. Returns 32
  // when the sequence is done, or the first laser that did not fit (the scan is full).
  int emit(const PreparedPacket& packet, int seq, int first_laser, fw::Scan& scan) noexcept;

  // Points one firing sequence can produce at most (32, or 64 in dual mode).
  static constexpr int kMaxPointsPerSequence = 64;

  const DecoderSettings& settings() const noexcept { return settings_; }
  // Seconds between consecutive firing sequences (46.08 us).
  static constexpr double sequence_period_s() noexcept { return fw::hdl32e::kBlockPeriodUs * 1e-6; }

  struct Counters {
    std::uint64_t zero_returns = 0;  // distance 0: no return
    std::uint64_t out_of_range = 0;  // outside [min_range, max_range]
  };
  const Counters& counters() const noexcept { return counters_; }

 private:
  template <bool Dual, AzimuthInterpolation Interp, bool Rotation>
  int emit_sequence(const PreparedPacket& packet, int seq, int first_laser, fw::Scan& scan) noexcept;

  DecoderSettings settings_;
  std::array<float, 32> cos_vert_{}, sin_vert_{};
  std::array<float, 32> cos_rot_{}, sin_rot_{};  // of -rotation correction
  std::array<float, 32> dist_corr_{};
  std::array<float, 32> rotation_deg_{};
  std::array<std::uint32_t, 32> raw_min_{}, raw_max_{};  // range limits in raw 2 mm counts
  std::array<float, 32> firing_offset_f_{};
  std::array<std::uint8_t, 32> ring_{};
  std::array<double, 32> firing_offset_s_{};  // laser j's time after the sequence's first firing
  std::array<float, 32> firing_fraction_{};   // the same, as a fraction of the sequence period
  // VeloView's fraction, evaluated as it does in double for each block: its rounding of exact
  // halves depends on the block index through cancellation, and Rounded reproduces it bit for bit.
  std::array<std::array<double, 32>, 12> veloview_fraction_{};
  bool has_rotation_ = false;
  Counters counters_;
};

}  // namespace tnr::drivers
