// ElevationMap: construction, the moving window, insertion and cell access. Classification is
// in cell_classifier.cpp, feature extraction and point labelling in features.cpp.
#include "tnr/mapping/elevation_map.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "elevation_map_impl.hpp"

namespace tnr::mapping {

using detail::Cell;

ElevationMap::Impl::Impl(const ElevationMapConfig& c) : config(c) {
  // Clamp to what the storage can represent; validation with messages is the loader's job.
  config.resolution_m = std::max(config.resolution_m, 0.01);
  config.size_m = std::max(config.size_m, config.resolution_m);
  config.max_intervals = std::clamp(config.max_intervals, 2, 16);
  config.plane_fit_radius_cells = std::clamp(config.plane_fit_radius_cells, 1, kMaxFitRadius);
  config.min_points_per_cell = std::max(config.min_points_per_cell, 1);
  config.features_per_class = std::max(config.features_per_class, 0);
  grid.resolution = config.resolution_m;
  grid.inv_resolution = 1.0 / config.resolution_m;
  grid.n = std::max(1, static_cast<int>(std::lround(config.size_m / config.resolution_m)));
  grid.inv_n = 1.0 / grid.n;
  grid.centre_on(0.0, 0.0);
  interval_capacity = config.max_intervals;
  const std::size_t n2 = static_cast<std::size_t>(grid.n) * static_cast<std::size_t>(grid.n);
  cells.assign(n2, Cell{});
  if (interval_capacity > detail::kInlineIntervals)
    wide_intervals.assign(n2 * static_cast<std::size_t>(interval_capacity), detail::Interval{});
  touched.assign(std::min(config.max_touched_cells, n2), 0u);
  dirty.assign(n2 + 1, 0u);  // +1: the branch-free append writes one past the last listed cell
  reservoir.assign(static_cast<std::size_t>(config.features_per_class) * kPointClassCount, 0u);
  join_m = static_cast<float>(config.interval_join_m);
  robot_height_m = static_cast<float>(config.robot_height_m);
  edge_height_m = static_cast<float>(config.edge_height_m);
  vertical_m2 = static_cast<float>(config.vertical_variance_m2);
  const double max_slope = std::tan((90.0 - config.traversable_normal_deg) * std::numbers::pi / 180.0);
  max_slope2 = static_cast<float>(max_slope * max_slope);
  min_range2 = config.min_range_m * config.min_range_m;
  max_range2 = config.max_range_m * config.max_range_m;
  variance_base = static_cast<float>(config.variance_base_m2);
  variance_per_m = static_cast<float>(config.variance_per_m_m2);
}

// The insert loop, in blocks: first each point of the block is checked, transformed and mapped
// to its cell, whose cache line is prefetched; then the block is fused in point order. A scan's
// consecutive returns (32 lasers, ranges 1-100 m) land in cells far apart in the grid, so
// without the prefetch every point waits for a memory access; with it the block's misses
// overlap. The order of the updates, hence every result, is that of the points.
template <class PointAt>
InsertStats ElevationMap::Impl::insert_points(std::size_t count, PointAt point_at,
                                              const Eigen::Isometry3d& T_map_sensor) noexcept {
  InsertStats st;
  const std::size_t before = touched_count;
  const Eigen::Matrix3f R = T_map_sensor.linear().cast<float>();
  // Floats carry only the offset from the sensor's lattice cell: a map-frame translation at UTM
  // scale (4e6 m), cast to float whole, would lose the cell (float's step there is 0.5 m).
  const Eigen::Vector3d& t_map = T_map_sensor.translation();
  if (!t_map.allFinite() || std::abs(t_map.x()) > kMaxCoordinateM || std::abs(t_map.y()) > kMaxCoordinateM) {
    st.outside_grid = count;
    return st;
  }
  const std::int64_t i0 = grid.lattice(t_map.x()), j0 = grid.lattice(t_map.y());
  const Eigen::Vector3f t =
      (t_map - Eigen::Vector3d(static_cast<double>(i0) * grid.resolution, static_cast<double>(j0) * grid.resolution, 0.0))
          .cast<float>();
  constexpr std::size_t kBlock = 32;  // enough misses in flight; small enough to stay in L1
  struct Pending {
    std::uint32_t slot;
    float z, r;  // map-frame height, sensor variance (seed 002, Fig. 3)
  };
  Pending pending[kBlock];
  const bool inline_intervals = wide_intervals.empty();
  for (std::size_t k0 = 0; k0 < count; k0 += kBlock) {
    const std::size_t k1 = std::min(count, k0 + kBlock);
    std::size_t np = 0;
    for (std::size_t k = k0; k < k1; ++k) {
      const Eigen::Vector3f p = point_at(k);
      if (!p.allFinite() || (p.x() == 0 && p.y() == 0 && p.z() == 0)) {
        ++st.invalid;
        continue;
      }
      const float r2 = p.squaredNorm();
      if (r2 < min_range2 || r2 > max_range2) {
        ++st.out_of_range;
        continue;
      }
      const Eigen::Vector3f q = R * p + t;
      const std::int64_t i = i0 + grid.lattice(q.x()), j = j0 + grid.lattice(q.y());
      if (!grid.inside(i, j)) {
        ++st.outside_grid;
        continue;
      }
      const std::size_t slot = grid.storage_inside(i, j);
      __builtin_prefetch(&cells[slot], 1);
      // Sensor model (seed 002, Fig. 3): the height variance grows linearly with the range.
      pending[np++] = {static_cast<std::uint32_t>(slot), q.z(), variance_base + variance_per_m * std::sqrt(r2)};
    }
    st.inserted += np;
    for (std::size_t k = 0; k < np; ++k) {
      const std::size_t slot = pending[k].slot;
      const float z = pending[k].z;
      Cell& c = cells[slot];
      if (c.count == 0) ++observed;
      detail::fuse_height(c, z, pending[k].r);
      detail::Interval* iv =
          inline_intervals ? c.iv : wide_intervals.data() + slot * static_cast<std::size_t>(interval_capacity);
      c.intervals = detail::add_to_intervals(iv, c.intervals, interval_capacity, z, join_m);
      if (!(c.flags & detail::kQueued)) {
        if (touched_count < touched.size()) {
          touched[touched_count++] = static_cast<std::uint32_t>(slot);
          c.flags |= detail::kQueued;
        } else {
          touched_overflow = true;
        }
      }
    }
  }
  st.touched_cells = touched_count - before;
  return st;
}

ElevationMap::ElevationMap(const ElevationMapConfig& config) : impl_(std::make_unique<Impl>(config)) {}
ElevationMap::~ElevationMap() = default;
ElevationMap::ElevationMap(ElevationMap&&) noexcept = default;
ElevationMap& ElevationMap::operator=(ElevationMap&&) noexcept = default;

const ElevationMapConfig& ElevationMap::config() const noexcept { return impl_->config; }
int ElevationMap::cells_per_side() const noexcept { return impl_->grid.n; }

Eigen::Vector2d ElevationMap::centre() const noexcept {
  const auto& g = impl_->grid;
  return {g.centre_of(g.min_i + g.n / 2), g.centre_of(g.min_j + g.n / 2)};
}

void ElevationMap::move_to(const Eigen::Vector2d& xy) noexcept {
  Impl& m = *impl_;
  detail::GridIndex next = m.grid;
  next.centre_on(xy.x(), xy.y());
  const std::int64_t di = next.min_i - m.grid.min_i, dj = next.min_j - m.grid.min_j;
  const int n = m.grid.n;
  if (di == 0 && dj == 0) return;
  if (std::abs(di) >= n || std::abs(dj) >= n) {
    for (std::size_t s = 0; s < m.cells.size(); ++s) m.clear_slot(s);
  } else {
    // Columns (x) that leave the window: their slots now stand for the entering columns.
    const std::int64_t c0 = di > 0 ? m.grid.min_i : m.grid.min_i + n + di;
    for (std::int64_t k = 0; k < std::abs(di); ++k) {
      const int col = detail::GridIndex::wrap(c0 + k, n);
      for (int row = 0; row < n; ++row) m.clear_slot(static_cast<std::size_t>(row) * n + col);
    }
    const std::int64_t r0 = dj > 0 ? m.grid.min_j : m.grid.min_j + n + dj;
    for (std::int64_t k = 0; k < std::abs(dj); ++k) {
      const int row = detail::GridIndex::wrap(r0 + k, n);
      for (int col = 0; col < n; ++col) m.clear_slot(static_cast<std::size_t>(row) * n + col);
    }
  }
  m.grid = next;
}

void ElevationMap::clear() noexcept {
  Impl& m = *impl_;
  std::fill(m.cells.begin(), m.cells.end(), Cell{});
  m.touched_count = 0;
  m.touched_overflow = false;
  m.observed = 0;
}

InsertStats ElevationMap::insert(const fw::Scan& scan, const Eigen::Isometry3d& T_map_sensor) noexcept {
  const auto xs = scan.x(), ys = scan.y(), zs = scan.z();
  return impl_->insert_points(
      xs.size(), [&](std::size_t k) { return Eigen::Vector3f(xs[k], ys[k], zs[k]); }, T_map_sensor);
}

InsertStats ElevationMap::insert(std::span<const Eigen::Vector3f> points_sensor,
                                 const Eigen::Isometry3d& T_map_sensor) noexcept {
  return impl_->insert_points(
      points_sensor.size(), [&](std::size_t k) { return points_sensor[k]; }, T_map_sensor);
}

CellView ElevationMap::Impl::view_of(std::size_t slot) const noexcept {
  const Cell& c = cells[slot];
  const detail::GridIndex::SlotPos p = grid.position(slot);
  CellView v;
  v.centre = {grid.centre_of(grid.lattice_i(p)), grid.centre_of(grid.lattice_j(p))};
  v.cls = c.cls;
  v.height = c.height;
  v.variance = c.variance;
  v.lowest = lowest_of(slot);
  v.min_z = min_z_of(slot);
  v.max_z = max_z_of(slot);
  v.height_spread = c.spread();
  v.mean = c.mean;
  v.count = c.count;
  v.intervals = c.intervals;
  v.feature = feature_of(slot);
  return v;
}

std::optional<CellView> ElevationMap::cell_at(const Eigen::Vector2d& xy) const noexcept {
  const Impl& m = *impl_;
  const std::int64_t i = m.grid.lattice(xy.x()), j = m.grid.lattice(xy.y());
  if (!m.grid.inside(i, j)) return std::nullopt;
  const std::size_t slot = m.grid.storage(i, j);
  if (m.cells[slot].count == 0) return std::nullopt;
  return m.view_of(slot);
}

bool ElevationMap::observed_at(int col, int row, CellView& out) const noexcept {
  const Impl& m = *impl_;
  if (col < 0 || row < 0 || col >= m.grid.n || row >= m.grid.n) return false;
  const std::size_t slot = m.grid.storage(m.grid.min_i + col, m.grid.min_j + row);
  if (m.cells[slot].count == 0) return false;
  out = m.view_of(slot);
  return true;
}

std::size_t ElevationMap::observed_cells() const noexcept { return impl_->observed; }

std::array<std::size_t, kPointClassCount> ElevationMap::class_counts() const noexcept {
  std::array<std::size_t, kPointClassCount> counts{};
  for (const Cell& c : impl_->cells)
    if (c.count > 0) ++counts[index_of(c.cls)];
  return counts;
}

std::size_t ElevationMap::footprint_bytes() const noexcept {
  const Impl& m = *impl_;
  return sizeof(Impl) + m.cells.capacity() * sizeof(Cell) + m.wide_intervals.capacity() * sizeof(detail::Interval) +
         (m.touched.capacity() + m.dirty.capacity() + m.reservoir.capacity()) * sizeof(std::uint32_t);
}

}  // namespace tnr::mapping
