// Node blob encoding, version 1 (docs/map_format.md). Little-endian throughout (x86-64 and
// aarch64, the robot PCs; a static_assert stops a big-endian build from writing wrong files).
//
// Why this layout: a node is ~20k classified points. float32 xyz + float32 variance + uint8
// class keeps the local map bit-exact (17 bytes a point); the floats are byte-shuffled (all
// first bytes, then all second bytes, ...) before zlib, because the sign/exponent bytes of
// nearby coordinates are nearly constant and compress to almost nothing once grouped, where
// interleaved they defeat deflate's matcher.
#include "node_codec.hpp"

#include <zlib.h>

#include <bit>
#include <cstring>

namespace tnr::mapping::detail {
namespace {

static_assert(std::endian::native == std::endian::little, "the map format is little-endian");

constexpr std::uint8_t kMagic[4] = {'T', 'N', 'R', 'N'};
constexpr std::uint8_t kFlagDeflated = 1;

void put_u32(std::uint8_t* p, std::uint32_t v) { std::memcpy(p, &v, 4); }
std::uint32_t get_u32(const std::uint8_t* p) {
  std::uint32_t v;
  std::memcpy(&v, p, 4);
  return v;
}

// planes[b * count + i] = byte b of value i.
void shuffle(const std::vector<float>& values, std::uint8_t* out) {
  const std::size_t count = values.size();
  const auto* in = reinterpret_cast<const std::uint8_t*>(values.data());
  for (std::size_t i = 0; i < count; ++i)
    for (std::size_t b = 0; b < 4; ++b) out[b * count + i] = in[i * 4 + b];
}

void unshuffle(const std::uint8_t* in, std::size_t count, float* values) {
  auto* out = reinterpret_cast<std::uint8_t*>(values);
  for (std::size_t i = 0; i < count; ++i)
    for (std::size_t b = 0; b < 4; ++b) out[i * 4 + b] = in[b * count + i];
}

}  // namespace

std::uint32_t crc32_of(std::span<const std::uint8_t> bytes, std::uint32_t crc) noexcept {
  // zlib takes uInt lengths: feed large ranges in pieces.
  std::size_t done = 0;
  while (done < bytes.size()) {
    const std::size_t piece = std::min<std::size_t>(bytes.size() - done, 1u << 30);
    crc = static_cast<std::uint32_t>(::crc32(crc, bytes.data() + done, static_cast<uInt>(piece)));
    done += piece;
  }
  return crc;
}

void encode_node_blob(const MapNode& node, std::vector<std::uint8_t>& out, int zlib_level) {
  const FeatureCloud& cloud = node.local_map;
  const std::size_t n = cloud.size(), m = node.raw_points.size();
  std::vector<float> floats;
  floats.reserve(4 * n + 3 * m);
  for (int a = 0; a < 3; ++a)
    for (const auto& p : cloud.points()) floats.push_back(p[a]);
  floats.insert(floats.end(), cloud.variances().begin(), cloud.variances().end());
  for (int a = 0; a < 3; ++a)
    for (const auto& p : node.raw_points) floats.push_back(p[a]);

  std::vector<std::uint8_t> payload(floats.size() * 4 + n);
  shuffle(floats, payload.data());
  if (n > 0) std::memcpy(payload.data() + floats.size() * 4, cloud.classes().data(), n);

  std::uint8_t flags = 0;
  std::vector<std::uint8_t> packed;
  if (zlib_level != 0 && !payload.empty()) {
    uLongf packed_len = compressBound(static_cast<uLong>(payload.size()));
    packed.resize(packed_len);
    if (compress2(packed.data(), &packed_len, payload.data(), static_cast<uLong>(payload.size()), zlib_level) == Z_OK &&
        packed_len < payload.size()) {
      packed.resize(packed_len);
      flags |= kFlagDeflated;
    }
  }
  const std::vector<std::uint8_t>& body = (flags & kFlagDeflated) ? packed : payload;

  out.assign(kNodeHeaderBytes + body.size(), 0);
  std::memcpy(out.data(), kMagic, 4);
  out[4] = kNodeEncodingVersion;
  out[5] = flags;
  put_u32(out.data() + 8, static_cast<std::uint32_t>(n));
  put_u32(out.data() + 12, static_cast<std::uint32_t>(m));
  put_u32(out.data() + 16, static_cast<std::uint32_t>(payload.size()));
  put_u32(out.data() + 20, static_cast<std::uint32_t>(body.size()));
  if (!body.empty()) std::memcpy(out.data() + kNodeHeaderBytes, body.data(), body.size());
}

bool decode_node_blob(std::span<const std::uint8_t> blob, MapNode& node, std::string& error) {
  if (blob.size() < kNodeHeaderBytes || std::memcmp(blob.data(), kMagic, 4) != 0)
    return error = "not a node blob (no TNRN header)", false;
  if (blob[4] != kNodeEncodingVersion)
    return error = "node blob encoding " + std::to_string(blob[4]) + " is unknown to this tnr (reads " +
                   std::to_string(kNodeEncodingVersion) + ")", false;
  const std::uint8_t flags = blob[5];
  if ((flags & ~kFlagDeflated) != 0) return error = "node blob has unknown flags", false;
  const std::uint64_t n = get_u32(blob.data() + 8), m = get_u32(blob.data() + 12);
  const std::uint64_t size = get_u32(blob.data() + 16), stored = get_u32(blob.data() + 20);
  if (size != 17 * n + 12 * m) return error = "node blob sizes disagree with its point counts", false;
  if (stored != blob.size() - kNodeHeaderBytes) return error = "node blob is truncated", false;
  const std::uint8_t* body = blob.data() + kNodeHeaderBytes;
  std::vector<std::uint8_t> payload;
  if (flags & kFlagDeflated) {
    // Deflate cannot expand more than ~1032:1: a larger claim is a lie, refused before allocating.
    if (size > stored * 1100 + 1024) return error = "node blob claims an impossible inflated size", false;
    payload.resize(size);
    uLongf len = static_cast<uLongf>(size);
    if (uncompress(payload.data(), &len, body, static_cast<uLong>(stored)) != Z_OK || len != size)
      return error = "node blob does not inflate to its stated size", false;
    body = payload.data();
  } else if (stored != size) {
    return error = "node blob sizes disagree", false;
  }
  const std::uint8_t* classes = body + 4 * (4 * n + 3 * m);
  for (std::uint64_t i = 0; i < n; ++i)
    if (classes[i] >= kPointClassCount) return error = "node blob holds an unknown point class " + std::to_string(classes[i]), false;

  std::vector<float> floats(4 * n + 3 * m);
  unshuffle(body, floats.size(), floats.data());
  if (node.local_map.capacity() < n) node.local_map = FeatureCloud(n);
  node.local_map.clear();
  for (std::uint64_t i = 0; i < n; ++i)
    node.local_map.push(Eigen::Vector3f(floats[i], floats[n + i], floats[2 * n + i]), static_cast<PointClass>(classes[i]),
                        floats[3 * n + i]);
  node.raw_points.resize(m);
  const float* raw = floats.data() + 4 * n;
  for (std::uint64_t i = 0; i < m; ++i) node.raw_points[i] = Eigen::Vector3f(raw[i], raw[m + i], raw[2 * m + i]);
  return true;
}

}  // namespace tnr::mapping::detail
