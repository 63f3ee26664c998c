// The static grid: build, and the 2D DDA walk (Amanatides & Woo) along a ray's footprint.
#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "world_impl.hpp"

namespace tnr::sim {

namespace {
constexpr std::size_t kMaxCells = 1u << 20;
constexpr int kGlobalCells = 48;  // a primitive over more cells than this is tested by every ray
}  // namespace

void StaticGrid::build(const std::vector<Primitive>& prims) {
  offsets.clear(), items.clear(), global.clear(), circles.clear();
  circles.reserve(prims.size());
  for (const Primitive& p : prims) {
    double cx = p.center.x(), cy = p.center.y(), r = 0;
    switch (p.kind) {
      case PrimitiveKind::box: r = std::hypot(p.size.x(), p.size.y()); break;
      case PrimitiveKind::cylinder:
      case PrimitiveKind::sphere: r = p.size.x(); break;
      case PrimitiveKind::rect: {
        const Bounds b = bounds(p);
        cx = 0.5 * (b.x0 + b.x1), cy = 0.5 * (b.y0 + b.y1), r = 0.5 * std::hypot(b.x1 - b.x0, b.y1 - b.y0);
        break;
      }
    }
    r += 1e-3;
    circles.push_back({cx, cy, r * r});
  }
  double bx0 = std::numeric_limits<double>::infinity(), by0 = bx0, bz0 = bx0;
  double bx1 = -bx0, by1 = -bx0, bz1 = -bx0;
  for (const Primitive& p : prims) {
    const Bounds b = bounds(p);
    bx0 = std::min(bx0, b.x0), by0 = std::min(by0, b.y0), bz0 = std::min(bz0, b.z0);
    bx1 = std::max(bx1, b.x1), by1 = std::max(by1, b.y1), bz1 = std::max(bz1, b.z1);
  }
  if (prims.empty()) {
    nx = ny = 0;
    offsets.assign(1, 0);
    return;
  }
  // About one primitive per cell, in [0.5, 4] m: fine enough that a forest's trunks do not
  // share cells, coarse enough that an open terrace is crossed in a few steps.
  const double area = std::max((bx1 - bx0) * (by1 - by0), 1.0);
  cell = std::clamp(std::sqrt(area / static_cast<double>(prims.size())), 0.5, 4.0);
  while (std::ceil((bx1 - bx0) / cell) * std::ceil((by1 - by0) / cell) > static_cast<double>(kMaxCells)) cell *= 2;
  x0 = bx0, y0 = by0;
  nx = std::max(1, static_cast<int>(std::ceil((bx1 - bx0) / cell)));
  ny = std::max(1, static_cast<int>(std::ceil((by1 - by0) / cell)));
  z_low = bz0, z_high = bz1;

  const auto cell_range = [&](const Bounds& b, int& ix0, int& iy0, int& ix1, int& iy1) {
    ix0 = std::clamp(static_cast<int>(std::floor((b.x0 - x0) / cell)), 0, nx - 1);
    iy0 = std::clamp(static_cast<int>(std::floor((b.y0 - y0) / cell)), 0, ny - 1);
    ix1 = std::clamp(static_cast<int>(std::floor((b.x1 - x0) / cell)), 0, nx - 1);
    iy1 = std::clamp(static_cast<int>(std::floor((b.y1 - y0) / cell)), 0, ny - 1);
  };
  std::vector<std::uint32_t> counts(static_cast<std::size_t>(nx) * ny + 1, 0);
  std::vector<bool> in_grid(prims.size(), false);
  for (std::size_t i = 0; i < prims.size(); ++i) {
    int ix0, iy0, ix1, iy1;
    cell_range(bounds(prims[i]), ix0, iy0, ix1, iy1);
    if ((ix1 - ix0 + 1) * (iy1 - iy0 + 1) > kGlobalCells) {
      global.push_back(static_cast<std::uint32_t>(i));
      continue;
    }
    in_grid[i] = true;
    for (int iy = iy0; iy <= iy1; ++iy)
      for (int ix = ix0; ix <= ix1; ++ix) ++counts[static_cast<std::size_t>(iy) * nx + ix];
  }
  offsets.assign(counts.size(), 0);
  for (std::size_t c = 0; c + 1 < counts.size(); ++c) offsets[c + 1] = offsets[c] + counts[c];
  items.assign(offsets.back(), 0);
  item_z.assign(offsets.back(), ZRange{0, 0});
  std::vector<std::uint32_t> fill(offsets.begin(), offsets.end() - 1);
  for (std::size_t i = 0; i < prims.size(); ++i) {
    if (!in_grid[i]) continue;
    int ix0, iy0, ix1, iy1;
    const Bounds bb = bounds(prims[i]);
    cell_range(bb, ix0, iy0, ix1, iy1);
    const ZRange z{static_cast<float>(bb.z0 - 1e-3), static_cast<float>(bb.z1 + 1e-3)};
    for (int iy = iy0; iy <= iy1; ++iy)
      for (int ix = ix0; ix <= ix1; ++ix) {
        const std::uint32_t k = fill[static_cast<std::size_t>(iy) * nx + ix]++;
        items[k] = static_cast<std::uint32_t>(i);
        item_z[k] = z;
      }
  }
  // Each cell's items by rising z bottom (then index: deterministic), so the walk stops at
  // the first item starting above the ray's span in the cell (canopies over a low ray).
  std::vector<std::pair<ZRange, std::uint32_t>> cell_items;
  for (std::size_t c = 0; c + 1 < offsets.size(); ++c) {
    cell_items.clear();
    for (std::uint32_t k = offsets[c]; k < offsets[c + 1]; ++k) cell_items.push_back({item_z[k], items[k]});
    std::sort(cell_items.begin(), cell_items.end(), [](const auto& l, const auto& r) {
      return l.first.low != r.first.low ? l.first.low < r.first.low : l.second < r.second;
    });
    for (std::uint32_t k = offsets[c]; k < offsets[c + 1]; ++k)
      item_z[k] = cell_items[k - offsets[c]].first, items[k] = cell_items[k - offsets[c]].second;
  }
}

bool World::Impl::cast_static_brute(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_min, double& best,
                                    Eigen::Vector3d& normal, std::uint32_t& index) const noexcept {
  bool found = false;
  double t;
  Eigen::Vector3d n;
  for (std::size_t i = 0; i < prims.size(); ++i) {
    if (intersect(prims[i], o, d, t_min, best, t, n)) best = t, normal = n, index = static_cast<std::uint32_t>(i), found = true;
  }
  return found;
}

bool World::Impl::cast_static(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_min, double& best,
                              Eigen::Vector3d& normal, std::uint32_t& index) const noexcept {
  constexpr double inf = std::numeric_limits<double>::infinity();
  constexpr double kTiny = 1e-12;
  bool found = false;
  double t;
  Eigen::Vector3d n;
  for (const std::uint32_t i : grid.global)
    if (intersect(prims[i], o, d, t_min, best, t, n)) best = t, normal = n, index = i, found = true;
  if (grid.nx == 0) return found;

  // Clip the ray to the slab of the grid's primitives and to the grid's footprint.
  double a = t_min, b = best;
  const auto clip = [&](double origin, double dir, double lo, double hi) {
    if (std::abs(dir) < kTiny) {
      if (origin < lo || origin > hi) b = -inf;
      return;
    }
    const double t0 = (lo - origin) / dir, t1 = (hi - origin) / dir;
    a = std::max(a, std::min(t0, t1));
    b = std::min(b, std::max(t0, t1));
  };
  clip(o.z(), d.z(), grid.z_low, grid.z_high);
  clip(o.x(), d.x(), grid.x0, grid.x0 + grid.nx * grid.cell);
  clip(o.y(), d.y(), grid.y0, grid.y0 + grid.ny * grid.cell);
  if (!(a < b)) return found;

  const double px = o.x() + a * d.x() - grid.x0, py = o.y() + a * d.y() - grid.y0;
  int ix = std::clamp(static_cast<int>(std::floor(px / grid.cell)), 0, grid.nx - 1);
  int iy = std::clamp(static_cast<int>(std::floor(py / grid.cell)), 0, grid.ny - 1);
  const int sx = d.x() > 0 ? 1 : -1, sy = d.y() > 0 ? 1 : -1;
  const bool mx = std::abs(d.x()) >= kTiny, my = std::abs(d.y()) >= kTiny;
  double next_x = mx ? (grid.x0 + (ix + (sx > 0 ? 1 : 0)) * grid.cell - o.x()) / d.x() : inf;
  double next_y = my ? (grid.y0 + (iy + (sy > 0 ? 1 : 0)) * grid.cell - o.y()) / d.y() : inf;
  const double step_x = mx ? grid.cell / std::abs(d.x()) : inf, step_y = my ? grid.cell / std::abs(d.y()) : inf;
  // The ray's xy line: a primitive whose footprint circle it misses is skipped. h2 * dist^2
  // = cross^2, so the test needs no division (and passes everything for a vertical ray).
  const double h2 = d.x() * d.x() + d.y() * d.y();
  // Mailbox: the last few primitives tested exactly (a canopy spans several cells).
  constexpr unsigned kRecent = 8;
  std::uint32_t recent[kRecent];
  unsigned recent_count = 0;
  double enter = a;
  for (;;) {
    const std::size_t c = static_cast<std::size_t>(iy) * grid.nx + ix;
    const double exit = std::min(next_x, next_y);
    // The ray's z span inside this cell (up to the best hit so far).
    const double za = o.z() + enter * d.z(), zb = o.z() + std::min(exit, best) * d.z();
    const float z_lo = static_cast<float>(std::min(za, zb)), z_hi = static_cast<float>(std::max(za, zb));
    for (std::uint32_t k = grid.offsets[c]; k < grid.offsets[c + 1]; ++k) {
      if (grid.item_z[k].low > z_hi) break;  // sorted by low: so are all the rest
      if (grid.item_z[k].high < z_lo) continue;
      const std::uint32_t i = grid.items[k];
      const StaticGrid::Circle& cc = grid.circles[i];
      const double cross = (cc.x - o.x()) * d.y() - (cc.y - o.y()) * d.x();
      if (cross * cross > cc.r2 * h2) continue;
      bool seen = false;
      for (unsigned j = 0; j < std::min(recent_count, kRecent); ++j) seen |= recent[j] == i;
      if (seen) continue;
      recent[recent_count++ % kRecent] = i;
      if (intersect(prims[i], o, d, t_min, best, t, n)) best = t, normal = n, index = i, found = true;
    }
    enter = exit;
    // A hit before this cell's exit cannot be beaten by anything in a later cell.
    if (best <= exit || exit >= b) break;
    if (next_x < next_y) {
      ix += sx;
      if (ix < 0 || ix >= grid.nx) break;
      next_x += step_x;
    } else {
      iy += sy;
      if (iy < 0 || iy >= grid.ny) break;
      next_y += step_y;
    }
  }
  return found;
}

}  // namespace tnr::sim
