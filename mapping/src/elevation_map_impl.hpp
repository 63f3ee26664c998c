#pragma once
// The storage of ElevationMap: every array sized once by the constructor.
#include <cstdint>
#include <vector>

#include "cell.hpp"
#include "grid_index.hpp"
#include "height_intervals.hpp"
#include "tnr/mapping/elevation_map.hpp"

namespace tnr::mapping {

struct ElevationMap::Impl {
  explicit Impl(const ElevationMapConfig& c);

  ElevationMapConfig config;
  detail::GridIndex grid;
  int interval_capacity = 4;
  std::vector<detail::Cell> cells;          // n*n, slot = (j mod n) * n + (i mod n)
  std::vector<detail::Interval> intervals;  // interval_capacity per cell
  // Cells updated since the last classify(): each slot once (kQueued), capacity fixed.
  std::vector<std::uint32_t> touched;
  std::size_t touched_count = 0;
  bool touched_overflow = false;  // some updates did not fit: the next classify() revisits all
  // Cells to reclassify (touched ones and their neighbours), each once (kDirty): at most n*n.
  std::vector<std::uint32_t> dirty;
  std::size_t dirty_count = 0;
  std::size_t observed = 0;
  // Feature sampling scratch: one reservoir of features_per_class slots per class.
  mutable std::vector<std::uint32_t> reservoir;

  // Derived from the config once.
  float join_m = 0.1f, robot_height_m = 0.8f, edge_height_m = 0.2f, vertical_m2 = 0.01f;
  float max_slope2 = 0;  // tan^2(90 deg - traversable_normal_deg)
  double min_range2 = 1, max_range2 = 1e4;

  detail::Interval* intervals_of(std::size_t slot) noexcept {
    return intervals.data() + slot * static_cast<std::size_t>(interval_capacity);
  }
  const detail::Interval* intervals_of(std::size_t slot) const noexcept {
    return intervals.data() + slot * static_cast<std::size_t>(interval_capacity);
  }
  void clear_slot(std::size_t slot) noexcept {
    detail::Cell& c = cells[slot];
    if (c.count > 0) --observed;
    const std::uint8_t keep = c.flags & (detail::kQueued | detail::kDirty);  // still listed
    c = detail::Cell{};
    c.flags = keep;
  }
  // Fuses one map-frame point measured at `range2` (squared range from the sensor).
  bool fuse(float x, float y, float z, float range) noexcept;
  // classify() parts (cell_classifier.cpp).
  void update_derived(std::size_t slot) noexcept;
  PointClass classify_slot(std::size_t slot) const noexcept;
  void mark_neighbourhood_dirty(std::size_t slot) noexcept;
  void classify_all() noexcept;
  void classify_touched() noexcept;
  // The point ICP uses for a classified cell (features.cpp).
  Eigen::Vector3f feature_of(std::size_t slot) const noexcept;
  CellView view_of(std::size_t slot) const noexcept;
};

}  // namespace tnr::mapping
