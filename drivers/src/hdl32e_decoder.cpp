#include "tnr/drivers/hdl32e_decoder.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "tnr/firmware_iface/byte_order.hpp"

namespace tnr::drivers {
namespace hdl = fw::hdl32e;
namespace {

constexpr double kRadPerUnit = std::numbers::pi / 18000.0;  // one 0.01 deg azimuth unit
// A sequence-to-sequence step above 3 deg is not rotation (20 Hz, the fastest setting, gives
// 0.33 deg): it is a lost packet or a corrupt azimuth, so it is not used to interpolate.
constexpr int kMaxPlausibleStep = 300;
constexpr std::uint8_t kLegacyProductByte = 0x00;  // "reserved" before firmware 2.2.20.0

int azimuth_delta(int from, int to) noexcept { return (to - from + 36000) % 36000; }

}  // namespace

const char* to_string(DecodeStatus s) noexcept {
  switch (s) {
    case DecodeStatus::Ok: return "ok";
    case DecodeStatus::WrongSize: return "wrong size";
    case DecodeStatus::BadBlockFlag: return "bad block flag";
    case DecodeStatus::UnknownReturnMode: return "unknown return mode";
    case DecodeStatus::WrongProduct: return "not an HDL-32E packet";
  }
  return "unknown";
}

Hdl32eDecoder::Hdl32eDecoder(const DecoderSettings& settings) : settings_(settings) {
  const auto& cal = settings_.calibration;
  ring_ = cal.rings();
  for (std::size_t j = 0; j < 32; ++j) {
    const double w = cal.lasers[j].vertical_deg * std::numbers::pi / 180.0;
    const double r = -cal.lasers[j].rotation_deg * std::numbers::pi / 180.0;
    cos_vert_[j] = static_cast<float>(std::cos(w));
    sin_vert_[j] = static_cast<float>(std::sin(w));
    cos_rot_[j] = static_cast<float>(std::cos(r));
    sin_rot_[j] = static_cast<float>(std::sin(r));
    dist_corr_[j] = static_cast<float>(cal.lasers[j].distance_m);
    rotation_deg_[j] = static_cast<float>(cal.lasers[j].rotation_deg);
    // The range limits as raw counts, decided in double (range = raw x 2 mm + correction) so a
    // limit on an exact 2 mm step is kept or dropped exactly as the settings say.
    const auto in_range = [&](double raw, bool lower) {
      const double range = raw * hdl::kDistanceUnitM + cal.lasers[j].distance_m;
      return lower ? range >= settings_.min_range_m : range <= settings_.max_range_m;
    };
    long lo = std::lround((settings_.min_range_m - cal.lasers[j].distance_m) / hdl::kDistanceUnitM);
    while (lo > 1 && in_range(static_cast<double>(lo - 1), true)) --lo;
    while (lo <= 65535 && !in_range(static_cast<double>(lo), true)) ++lo;
    long hi = std::lround((settings_.max_range_m - cal.lasers[j].distance_m) / hdl::kDistanceUnitM);
    while (hi < 65535 && in_range(static_cast<double>(hi + 1), false)) ++hi;
    while (hi >= 0 && !in_range(static_cast<double>(hi), false)) --hi;
    raw_min_[j] = static_cast<std::uint32_t>(std::clamp(lo, 1L, 65536L));
    raw_max_[j] = static_cast<std::uint32_t>(std::clamp(hi, 0L, 65535L));
    has_rotation_ = has_rotation_ || cal.lasers[j].rotation_deg != 0.0;
    const double firing_index = settings_.firing_timing == FiringTiming::Sequential ? static_cast<double>(j)
                                                                                     : static_cast<double>(j / 2);
    firing_offset_s_[j] = firing_index * hdl::kFiringPeriodUs * 1e-6;
    firing_offset_f_[j] = static_cast<float>(firing_offset_s_[j]);
    firing_fraction_[j] = static_cast<float>(firing_index * hdl::kFiringPeriodUs / hdl::kBlockPeriodUs);
    for (std::size_t b = 0; b < 12; ++b) {
      const double block0 = static_cast<double>(b) * hdl::kBlockPeriodUs;
      const double next0 = static_cast<double>(b + 1) * hdl::kBlockPeriodUs;
      veloview_fraction_[b][j] = ((block0 + firing_index * hdl::kFiringPeriodUs) - block0) / (next0 - block0);
    }
  }
}

DecodeStatus Hdl32eDecoder::prepare(std::span<const std::uint8_t> bytes, double stamp_s, float last_step,
                                    PreparedPacket& out) const noexcept {
  if (bytes.size() != hdl::kDataPacketSize) return DecodeStatus::WrongSize;
  const std::uint8_t* p = bytes.data();
  for (std::size_t b = 0; b < hdl::kBlocksPerPacket; ++b)
    if (fw::load_le16(p + hdl::kBlockSize * b) != hdl::kBlockFlag) return DecodeStatus::BadBlockFlag;

  const std::uint8_t mode_byte = p[1204];
  const std::uint8_t product = p[1205];
  if (product != hdl::kProductIdHdl32e && product != kLegacyProductByte) return DecodeStatus::WrongProduct;
  switch (settings_.return_mode) {
    case ReturnModeSetting::Auto:
      if (!hdl::is_known_return_mode(mode_byte)) return DecodeStatus::UnknownReturnMode;
      out.mode = static_cast<hdl::ReturnMode>(mode_byte);
      break;
    case ReturnModeSetting::Strongest: out.mode = hdl::ReturnMode::Strongest; break;
    case ReturnModeSetting::Last: out.mode = hdl::ReturnMode::Last; break;
    case ReturnModeSetting::Dual: out.mode = hdl::ReturnMode::Dual; break;
  }
  out.bytes = p;
  out.stamp_s = stamp_s;
  out.timestamp_us = fw::load_le32(p + 1200);
  out.return_mode_byte = mode_byte;
  const int bps = out.blocks_per_sequence();
  const int n = hdl::kBlocksPerPacket / bps;
  out.sequences = n;

  for (int s = 0; s < n; ++s) {
    const std::uint16_t raw = fw::load_le16(p + hdl::kBlockSize * static_cast<std::size_t>(s * bps) + 2);
    out.raw_azimuth[static_cast<std::size_t>(s)] = raw;
    out.azimuth[static_cast<std::size_t>(s)] = static_cast<std::uint16_t>(raw % 36000);
  }

  // Steps between consecutive sequences; implausible ones are replaced by the packet's mean.
  float sum = 0;
  int valid = 0;
  std::array<int, 12> step{};
  for (int s = 0; s + 1 < n; ++s) {
    step[static_cast<std::size_t>(s)] = azimuth_delta(out.azimuth[static_cast<std::size_t>(s)], out.azimuth[static_cast<std::size_t>(s + 1)]);
    if (step[static_cast<std::size_t>(s)] <= kMaxPlausibleStep) {
      sum += static_cast<float>(step[static_cast<std::size_t>(s)]);
      ++valid;
    }
  }
  const float fallback = valid > 0 ? sum / static_cast<float>(valid) : last_step;
  for (int s = 0; s + 1 < n; ++s) {
    const int d = step[static_cast<std::size_t>(s)];
    out.azimuth_step[static_cast<std::size_t>(s)] = d <= kMaxPlausibleStep ? static_cast<float>(d) : fallback;
  }
  // The last sequence has no successor in this packet: it turns at the rate of the one before.
  out.azimuth_step[static_cast<std::size_t>(n - 1)] = n >= 2 ? out.azimuth_step[static_cast<std::size_t>(n - 2)] : fallback;

  // Times: the stamp marks the last firing (manual) or the first (velodyne_decoder).
  const double period = sequence_period_s();
  const double last_firing = (n - 1) * period + firing_offset_s_[31];
  const double first = settings_.packet_stamp == PacketStamp::LastFiring ? stamp_s - last_firing : stamp_s;
  for (int s = 0; s < n; ++s) out.time_s[static_cast<std::size_t>(s)] = first + s * period;
  return DecodeStatus::Ok;
}

int Hdl32eDecoder::emit(const PreparedPacket& packet, int seq, int first_laser, fw::Scan& scan) noexcept {
  // One instantiation per (return layout, interpolation, rotation): no per-point branching.
  const bool dual = packet.mode == hdl::ReturnMode::Dual;
  const auto dispatch = [&]<bool Dual>() {
    switch (settings_.azimuth_interpolation) {
      case AzimuthInterpolation::Exact:
        return has_rotation_ ? emit_sequence<Dual, AzimuthInterpolation::Exact, true>(packet, seq, first_laser, scan)
                             : emit_sequence<Dual, AzimuthInterpolation::Exact, false>(packet, seq, first_laser, scan);
      case AzimuthInterpolation::Rounded:
        return has_rotation_ ? emit_sequence<Dual, AzimuthInterpolation::Rounded, true>(packet, seq, first_laser, scan)
                             : emit_sequence<Dual, AzimuthInterpolation::Rounded, false>(packet, seq, first_laser, scan);
      case AzimuthInterpolation::None:
        break;
    }
    return has_rotation_ ? emit_sequence<Dual, AzimuthInterpolation::None, true>(packet, seq, first_laser, scan)
                         : emit_sequence<Dual, AzimuthInterpolation::None, false>(packet, seq, first_laser, scan);
  };
  return dual ? dispatch.template operator()<true>() : dispatch.template operator()<false>();
}

template <bool Dual, AzimuthInterpolation Interp, bool Rotation>
int Hdl32eDecoder::emit_sequence(const PreparedPacket& packet, int seq, int first_laser, fw::Scan& scan) noexcept {
  const std::size_t su = static_cast<std::size_t>(seq);
  const std::uint8_t* blk = packet.bytes + hdl::kBlockSize * static_cast<std::size_t>(seq * (Dual ? 2 : 1));
  const std::uint8_t* blk2 = blk + hdl::kBlockSize;  // dual: the strongest-return block
  const fw::ReturnKind single_kind =
      packet.mode == hdl::ReturnMode::Last ? fw::ReturnKind::Last : fw::ReturnKind::Strongest;
  const float az0 = packet.azimuth[su];
  const float step = packet.azimuth_step[su];
  const double a0 = az0 * kRadPerUnit;
  const float c0 = static_cast<float>(std::cos(a0)), s0 = static_cast<float>(std::sin(a0));
  const double t0 = packet.time_s[su];
  if (scan.empty()) scan.info().start_time_s = t0;
  const float t_base = static_cast<float>(t0 - scan.info().start_time_s);

  fw::Scan::Tail out = scan.tail();
  const std::size_t room = scan.room();
  std::size_t n = 0;
  int last_laser = -1;
  std::uint64_t zeros = 0, outside = 0;

  // Writes one echo of laser j; false when it is no return or out of range.
  const auto put = [&](int j, std::uint16_t raw, std::uint8_t inten, fw::ReturnKind kind, float ca, float sa,
                       float az_deg) {
    const std::size_t ju = static_cast<std::size_t>(j);
    if (raw == 0) {
      ++zeros;
      return;
    }
    if (raw < raw_min_[ju] || raw > raw_max_[ju]) {
      ++outside;
      return;
    }
    const float dist = static_cast<float>(raw) * static_cast<float>(hdl::kDistanceUnitM) + dist_corr_[ju];
    const float xy = dist * cos_vert_[ju];
    out.x[n] = xy * ca;
    out.y[n] = -xy * sa;
    out.z[n] = dist * sin_vert_[ju];
    out.distance[n] = dist;
    out.azimuth_deg[n] = az_deg;
    out.time_offset[n] = t_base + firing_offset_f_[ju];
    out.intensity[n] = inten;
    out.laser[n] = static_cast<std::uint8_t>(j);
    out.ring[n] = ring_[ju];
    out.ret[n] = kind;
    ++n;
    last_laser = j;
  };

  int j = first_laser;
  for (; j < 32; ++j) {
    if (room - n < (Dual ? 2u : 1u)) break;  // full: the caller opens the next scan and resumes at j
    const std::size_t ju = static_cast<std::size_t>(j);
    const std::uint8_t* ch = blk + 4 + 3 * ju;
    const std::uint16_t raw = fw::load_le16(ch);
    const std::uint8_t inten = ch[2];
    std::uint16_t raw2 = 0;
    std::uint8_t inten2 = 0;
    if constexpr (Dual) {
      raw2 = fw::load_le16(blk2 + 4 + 3 * ju);
      inten2 = blk2[6 + 3 * ju];
    }
    if (raw == 0 && raw2 == 0) {
      zeros += Dual ? 2 : 1;
      continue;
    }

    // The firing's azimuth: the block's, advanced by the head's turn since the block began.
    float delta = 0;  // 0.01 deg units
    if constexpr (Interp == AzimuthInterpolation::Exact) {
      delta = step * firing_fraction_[ju];
    } else if constexpr (Interp == AzimuthInterpolation::Rounded) {
      // VeloView: Round(diff * ((t(b, j) - t(b, 0)) / (t(b + 1, 0) - t(b, 0)))), halves away from 0.
      delta = static_cast<float>(static_cast<int>(static_cast<double>(step) * veloview_fraction_[su][ju] + 0.5));
    }
    // cos/sin(a0 + d) from cos/sin(a0) and a small d (< 0.1 rad): the series is exact to float precision.
    const float d = delta * static_cast<float>(kRadPerUnit);
    const float cd = 1.0f - 0.5f * d * d, sd = d - d * d * d * (1.0f / 6.0f);
    float ca = c0 * cd - s0 * sd, sa = s0 * cd + c0 * sd;
    float az_deg = (az0 + delta) * 0.01f;
    if constexpr (Rotation) {  // alpha = azimuth - rot_correction
      const float cr = cos_rot_[ju], sr = sin_rot_[ju];
      const float c = ca * cr - sa * sr;
      sa = sa * cr + ca * sr;
      ca = c;
      az_deg -= rotation_deg_[ju];
      if (az_deg < 0.0f) az_deg += 360.0f;
    }
    if (az_deg >= 360.0f) az_deg -= 360.0f;

    if constexpr (!Dual) {
      put(j, raw, inten, single_kind, ca, sa, az_deg);
    } else if (raw == raw2 && inten == inten2) {
      put(j, raw, inten, fw::ReturnKind::Both, ca, sa, az_deg);  // one echo: the last is also the strongest
    } else {
      put(j, raw, inten, fw::ReturnKind::Last, ca, sa, az_deg);
      put(j, raw2, inten2, fw::ReturnKind::Strongest, ca, sa, az_deg);
    }
  }
  if (n > 0) scan.commit(n, t0 + firing_offset_s_[static_cast<std::size_t>(last_laser)]);
  counters_.zero_returns += zeros;
  counters_.out_of_range += outside;
  return j;
}

}  // namespace tnr::drivers
