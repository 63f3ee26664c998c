#pragma once
// The storage of ElevationMap: every array sized once by the constructor.
#include <cstdint>
#include <vector>

#include "cell.hpp"
#include "grid_index.hpp"
#include "height_intervals.hpp"
#include "tnr/mapping/elevation_map.hpp"

namespace tnr::mapping {

inline constexpr int kMaxFitRadius = 5;  // plane_fit_radius_cells is clamped to 1..5

struct ElevationMap::Impl {
  explicit Impl(const ElevationMapConfig& c);

  ElevationMapConfig config;
  detail::GridIndex grid;
  int interval_capacity = 4;
  // n*n, slot = (j mod n) * n + (i mod n); 64-byte aligned (the cell's alignas).
  std::vector<detail::Cell> cells;
  // Only when interval_capacity > kInlineIntervals: interval_capacity per cell, used instead of
  // the cells' own. Empty for the shipped config.
  std::vector<detail::Interval> wide_intervals;
  // Cells updated since the last classify(): each slot once (kQueued), capacity fixed.
  std::vector<std::uint32_t> touched;
  std::size_t touched_count = 0;
  bool touched_overflow = false;  // some updates did not fit: the next classify() revisits all
  // Cells to reclassify (touched ones and their neighbours), each once (kDirty): at most n*n
  // (sized n*n + 1: the branch-free append always writes the next entry).
  std::vector<std::uint32_t> dirty;
  std::size_t dirty_count = 0;
  std::size_t observed = 0;
  // Feature sampling scratch: one reservoir of features_per_class slots per class.
  mutable std::vector<std::uint32_t> reservoir;

  // Derived from the config once.
  float join_m = 0.1f, robot_height_m = 0.8f, edge_height_m = 0.2f, vertical_m2 = 0.01f;
  float max_slope2 = 0;  // tan^2(90 deg - traversable_normal_deg)
  double min_range2 = 1, max_range2 = 1e4;
  float variance_base = 4e-4f, variance_per_m = 1e-4f;  // sensor model, float once

  detail::Interval* intervals_of(std::size_t slot) noexcept {
    return wide_intervals.empty() ? cells[slot].iv
                                  : wide_intervals.data() + slot * static_cast<std::size_t>(interval_capacity);
  }
  const detail::Interval* intervals_of(std::size_t slot) const noexcept {
    return wide_intervals.empty() ? cells[slot].iv
                                  : wide_intervals.data() + slot * static_cast<std::size_t>(interval_capacity);
  }
  void clear_slot(std::size_t slot) noexcept {
    detail::Cell& c = cells[slot];
    if (c.count > 0) --observed;
    const std::uint8_t keep = c.flags & (detail::kQueued | detail::kDirty);  // still listed
    c = detail::Cell{};
    c.flags = keep;
  }
  // The lowest and highest return: the hull of the intervals (0 for an empty cell).
  float min_z_of(std::size_t slot) const noexcept { return intervals_of(slot)[0].lo; }
  float max_z_of(std::size_t slot) const noexcept {
    const std::uint8_t k = cells[slot].intervals;
    return k > 0 ? intervals_of(slot)[k - 1].hi : 0.0f;
  }
  // The lowest traversable elevation: the top of the lowest interval.
  float lowest_of(std::size_t slot) const noexcept { return intervals_of(slot)[0].hi; }
  // A gap cell's overhang: the bottom of the interval above the gap (the deck's underside).
  float overhang_of(std::size_t slot) const noexcept {
    return cells[slot].intervals > 1 ? intervals_of(slot)[1].lo : cells[slot].height;
  }
  // insert(): both overloads, one loop (elevation_map.cpp).
  template <class PointAt>
  InsertStats insert_points(std::size_t count, PointAt point_at, const Eigen::Isometry3d& T_map_sensor) noexcept;
  // classify() parts (cell_classifier.cpp).
  void update_derived(std::size_t slot) noexcept;
  PointClass classify_slot(std::size_t slot) const noexcept;
  void mark_neighbourhood_dirty(std::size_t slot) noexcept;
  void prefetch_neighbourhood(std::size_t slot) const noexcept;
  void classify_all() noexcept;
  void classify_touched() noexcept;
  // The point ICP uses for a classified cell (features.cpp).
  Eigen::Vector3f feature_of(std::size_t slot) const noexcept;
  CellView view_of(std::size_t slot) const noexcept;
};

}  // namespace tnr::mapping
