#include "tnr/drivers/hdl32e_decoder.hpp"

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
    dist_corr_d_[j] = cal.lasers[j].distance_m;
    has_rotation_ = has_rotation_ || cal.lasers[j].rotation_deg != 0.0;
    const double firing_index = settings_.firing_timing == FiringTiming::Sequential ? static_cast<double>(j)
                                                                                     : static_cast<double>(j / 2);
    firing_offset_s_[j] = firing_index * hdl::kFiringPeriodUs * 1e-6;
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
  const bool dual = packet.mode == hdl::ReturnMode::Dual;
  const fw::ReturnKind single_kind =
      packet.mode == hdl::ReturnMode::Last ? fw::ReturnKind::Last : fw::ReturnKind::Strongest;
  const std::size_t su = static_cast<std::size_t>(seq);
  const std::uint8_t* blk = packet.bytes + hdl::kBlockSize * static_cast<std::size_t>(seq * packet.blocks_per_sequence());
  const std::uint8_t* blk2 = blk + hdl::kBlockSize;  // dual: the strongest-return block
  const double az0 = packet.azimuth[su];
  const float step = packet.azimuth_step[su];
  const double t0 = packet.time_s[su];
  const double a0 = az0 * kRadPerUnit;
  const float c0 = static_cast<float>(std::cos(a0)), s0 = static_cast<float>(std::sin(a0));
  const std::size_t need = dual ? 2 : 1;

  for (int j = first_laser; j < 32; ++j) {
    if (scan.capacity() - scan.size() < need) return j;
    const std::size_t ju = static_cast<std::size_t>(j);
    const std::uint8_t* ch = blk + 4 + 3 * ju;
    const std::uint16_t raw = fw::load_le16(ch);
    const std::uint8_t inten = ch[2];
    std::uint16_t raw2 = 0;
    std::uint8_t inten2 = 0;
    if (dual) {
      raw2 = fw::load_le16(blk2 + 4 + 3 * ju);
      inten2 = blk2[6 + 3 * ju];
    }
    if (raw == 0 && raw2 == 0) {
      counters_.zero_returns += dual ? 2 : 1;
      continue;
    }

    // The firing's azimuth: the block's, advanced by the head's turn since the block began.
    float delta = 0;  // 0.01 deg units
    switch (settings_.azimuth_interpolation) {
      case AzimuthInterpolation::Exact: delta = step * firing_fraction_[ju]; break;
      case AzimuthInterpolation::Rounded:
        // VeloView: Round(diff * ((t(b, j) - t(b, 0)) / (t(b + 1, 0) - t(b, 0)))), halves away from 0.
        delta = static_cast<float>(
            static_cast<int>(static_cast<double>(step) * veloview_fraction_[su][ju] + 0.5));
        break;
      case AzimuthInterpolation::None: break;
    }
    // cos/sin(a0 + d) from cos/sin(a0) and a small d (< 0.1 rad): the series is exact to float precision.
    const float d = delta * static_cast<float>(kRadPerUnit);
    const float cd = 1.0f - 0.5f * d * d, sd = d - d * d * d * (1.0f / 6.0f);
    float ca = c0 * cd - s0 * sd, sa = s0 * cd + c0 * sd;
    if (has_rotation_) {
      const float cr = cos_rot_[ju], sr = sin_rot_[ju];
      const float c = ca * cr - sa * sr;
      sa = sa * cr + ca * sr;
      ca = c;
    }
    float az_deg = static_cast<float>((az0 + delta) * 0.01 - settings_.calibration.lasers[ju].rotation_deg);
    if (az_deg >= 360.0f) az_deg -= 360.0f;
    if (az_deg < 0.0f) az_deg += 360.0f;

    fw::ScanPoint pt;
    pt.azimuth_deg = az_deg;
    pt.time_s = t0 + firing_offset_s_[ju];
    pt.laser = static_cast<std::uint8_t>(j);
    pt.ring = ring_[ju];
    const float cv = cos_vert_[ju], sv = sin_vert_[ju];
    auto add = [&](std::uint16_t r, std::uint8_t i, fw::ReturnKind kind) {
      if (r == 0) {
        ++counters_.zero_returns;
        return;
      }
      // In double, so that a range limit on an exact 2 mm step is not missed by float rounding.
      const double range = r * hdl::kDistanceUnitM + dist_corr_d_[ju];
      if (range < settings_.min_range_m || range > settings_.max_range_m) {
        ++counters_.out_of_range;
        return;
      }
      const float dist = static_cast<float>(range);
      const float xy = dist * cv;
      pt.x = xy * ca;
      pt.y = -xy * sa;
      pt.z = dist * sv;
      pt.distance = dist;
      pt.intensity = i;
      pt.ret = kind;
      scan.push(pt);
    };
    if (!dual) {
      add(raw, inten, single_kind);
    } else if (raw == raw2 && inten == inten2) {
      add(raw, inten, fw::ReturnKind::Both);  // one echo: the last is also the strongest
    } else {
      add(raw, inten, fw::ReturnKind::Last);
      add(raw2, inten2, fw::ReturnKind::Strongest);
    }
  }
  return 32;
}

}  // namespace tnr::drivers
