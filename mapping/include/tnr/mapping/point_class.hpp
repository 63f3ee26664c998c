#pragma once
// The cell classes of the extended elevation map (seed 002, Sections 3-4), shared by the mapper
// (which assigns them), the class-aware ICP (which matches only within a class, eq. 4), the
// safety layer (what is passable) and the map store. The numeric values are stored in map files:
// append new classes, never renumber.
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string_view>

namespace tnr::mapping {

enum class PointClass : std::uint8_t {
  Unknown = 0,      // not observed, or too few points to say
  Traversable = 1,  // sensed from above, fitted-plane normal elevation > 83 deg (seed 002, Sec. 4)
  Above = 2,        // sensed from above, but steeper than the traversable threshold
  Vertical = 3,     // height variance over the threshold: not observed from above (Sec. 3)
  Gap = 4,          // an interval gap higher than the robot: the space below is passable (Sec. 3)
  Edge = 5,         // more than 20 cm above its neighbours (Sec. 4)
};
inline constexpr std::size_t kPointClassCount = 6;

inline constexpr std::array<std::string_view, kPointClassCount> kPointClassNames = {
    "unknown", "traversable", "above", "vertical", "gap", "edge"};

constexpr std::string_view to_string(PointClass c) noexcept {
  const auto i = static_cast<std::size_t>(c);
  return i < kPointClassCount ? kPointClassNames[i] : std::string_view{"invalid"};
}

constexpr std::optional<PointClass> parse_point_class(std::string_view name) noexcept {
  for (std::size_t i = 0; i < kPointClassCount; ++i)
    if (kPointClassNames[i] == name) return static_cast<PointClass>(i);
  return std::nullopt;
}

constexpr std::size_t index_of(PointClass c) noexcept { return static_cast<std::size_t>(c); }

}  // namespace tnr::mapping
