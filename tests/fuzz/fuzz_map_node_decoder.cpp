// libFuzzer target for the map store's node blob decoder (mapping/src/node_codec.cpp), called
// directly on the bytes: the CRC the reader checks first is bypassed, so these are the
// checksummed-but-crafted blobs a corrupt or hostile *.tnrmap can hold. A failure is a crash, an
// out-of-bounds access or UB (ASan/UBSan), an exception, an allocation past -rss_limit_mb, a
// refusal without a reason, or an accepted blob whose nodes break the format: point counts other
// than the header's, a class past kPointClassCount, or a decode that the encoder (stored and
// deflated) does not write back to a blob decoding to the same bits. Decoding into a fresh node
// and into one reused from the previous input (the reader's path) must agree.
//   ./fuzz_map_node_decoder -max_len=65536 corpus/   (seeds: tests/fuzz/corpus/fuzz_map_node_decoder)
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <span>
#include <string>
#include <vector>

#include "node_codec.hpp"

namespace {

using tnr::mapping::MapNode;

std::uint32_t header_u32(std::span<const std::uint8_t> blob, std::size_t at) {
  std::uint32_t v;
  std::memcpy(&v, blob.data() + at, 4);
  return v;
}

template <typename T>
bool same_bits(std::span<const T> a, std::span<const T> b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size_bytes()) == 0);
}

// The local map and raw points, bit for bit (NaN payloads included).
bool same_node(const MapNode& a, const MapNode& b) {
  return same_bits(a.local_map.points(), b.local_map.points()) && same_bits(a.local_map.classes(), b.local_map.classes()) &&
         same_bits(a.local_map.variances(), b.local_map.variances()) &&
         same_bits(std::span<const Eigen::Vector3f>(a.raw_points), std::span<const Eigen::Vector3f>(b.raw_points));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace detail = tnr::mapping::detail;
  const std::span<const std::uint8_t> blob(data, size);
  MapNode fresh;
  std::string error;
  const bool ok = detail::decode_node_blob(blob, fresh, error);
  static MapNode reused;  // keeps the previous input's capacity, as MapReader's caller does
  std::string error2;
  if (detail::decode_node_blob(blob, reused, error2) != ok) std::abort();
  if (!ok) {
    if (error.empty() || error != error2) std::abort();
    return 0;
  }
  if (size < detail::kNodeHeaderBytes) std::abort();
  const std::size_t n = header_u32(blob, 8), m = header_u32(blob, 12);
  if (fresh.local_map.size() != n || fresh.raw_points.size() != m || !same_node(fresh, reused)) std::abort();
  for (const auto c : fresh.local_map.classes())
    if (static_cast<std::size_t>(c) >= tnr::mapping::kPointClassCount) std::abort();

  for (const int level : {0, 1}) {
    std::vector<std::uint8_t> again;
    detail::encode_node_blob(fresh, again, level);
    MapNode back;
    std::string why;
    if (!detail::decode_node_blob(again, back, why) || !same_node(fresh, back)) std::abort();
  }
  return 0;
}
