#include "synthetic_packets.hpp"

#include <cmath>

namespace tnr::test {
namespace hdl = fw::hdl32e;

std::vector<std::uint8_t> SyntheticStream::next(double* stamp_out) {
  hdl::DataPacket p;
  p.return_mode = static_cast<std::uint8_t>(mode);
  p.product_id = hdl::kProductIdHdl32e;
  const int n = sequences_per_packet();
  const int bps = 12 / n;
  for (int s = 0; s < n; ++s) {
    const auto az = static_cast<std::uint16_t>(static_cast<long>(std::floor(azimuth + s * step_units())) % 36000);
    for (int k = 0; k < bps; ++k) {
      hdl::Block& b = p.blocks[static_cast<std::size_t>(s * bps + k)];
      b.azimuth = az;
      for (int j = 0; j < 32; ++j) {
        const bool strongest_block = k == 1;
        const std::uint16_t d = strongest_block && second ? second(sequence + static_cast<std::uint64_t>(s), j)
                                                          : distance(sequence + static_cast<std::uint64_t>(s), j);
        b.distance[static_cast<std::size_t>(j)] = d;
        b.intensity[static_cast<std::size_t>(j)] = static_cast<std::uint8_t>(j + (strongest_block && second ? 100 : 0));
      }
    }
  }
  p.timestamp_us = timestamp_us;
  std::vector<std::uint8_t> bytes(hdl::kDataPacketSize);
  hdl::encode_data_packet(p, std::span<std::uint8_t, hdl::kDataPacketSize>(bytes.data(), bytes.size()));
  // The packet is stamped at its last firing (the manual's convention, the decoder's default).
  const double packet_span = ((n - 1) * hdl::kBlockPeriodUs + 31 * hdl::kFiringPeriodUs) * 1e-6;
  if (stamp_out) *stamp_out = stamp_s + packet_span;
  skip_packet();
  return bytes;
}

void SyntheticStream::skip_packet() {
  const int n = sequences_per_packet();
  azimuth += n * step_units();
  if (azimuth >= 36000.0) azimuth -= 36000.0;
  timestamp_us = static_cast<std::uint32_t>((timestamp_us + static_cast<std::uint32_t>(std::lround(n * hdl::kBlockPeriodUs))) %
                                            hdl::kMicrosecondsPerHour);
  stamp_s += n * hdl::kBlockPeriodUs * 1e-6;
  sequence += static_cast<std::uint64_t>(n);
}

}  // namespace tnr::test
