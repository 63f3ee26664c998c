#pragma once
// The node blob (docs/map_format.md, "Node blob"): a node's local map and optional raw points
// as one compact, self-checking byte string. Private to the store.
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "tnr/mapping/topometric_map.hpp"

namespace tnr::mapping::detail {

inline constexpr std::uint8_t kNodeEncodingVersion = 1;
inline constexpr std::size_t kNodeHeaderBytes = 24;

// Appends nothing: `out` is replaced by the blob of `node`'s local map and raw points.
void encode_node_blob(const MapNode& node, std::vector<std::uint8_t>& out, int zlib_level = 6);

// Decodes a blob into node.local_map and node.raw_points (id, time and pose untouched).
// False with `error` when the blob is malformed (its CRC is checked by the caller).
bool decode_node_blob(std::span<const std::uint8_t> blob, MapNode& node, std::string& error);

// CRC-32 (zlib's, the IEEE 802.3 polynomial) of a byte range, continuing from `crc`.
std::uint32_t crc32_of(std::span<const std::uint8_t> bytes, std::uint32_t crc = 0) noexcept;

}  // namespace tnr::mapping::detail
