#pragma once
// Grid indexing of the elevation map: map-frame metres <-> the global cell lattice <-> storage.
//
// The lattice is fixed in the map frame (cell (i, j) covers [i r, (i+1) r) x [j r, (j+1) r)), so
// a point always falls into the same lattice cell however the grid moved. The grid is a window
// of n x n consecutive lattice cells; lattice cell (i, j) is stored at (i mod n, j mod n). That
// is grid_map's circular buffer: moving the window changes which lattice cell a storage slot
// stands for without copying anything; only the slots that left need clearing.
#include <cmath>
#include <cstddef>
#include <cstdint>

namespace tnr::mapping::detail {

struct GridIndex {
  double resolution = 0.1;
  double inv_resolution = 10.0;
  int n = 0;               // cells per side
  std::int64_t min_i = 0;  // lattice index of the window's lowest column (x)
  std::int64_t min_j = 0;  // ... and row (y)

  // Far-off or non-finite coordinates map to a lattice index no window contains.
  std::int64_t lattice(double v) const noexcept {
    const double f = std::floor(v * inv_resolution);
    return f > -1e15 && f < 1e15 ? static_cast<std::int64_t>(f) : std::int64_t{1} << 62;
  }
  bool inside(std::int64_t i, std::int64_t j) const noexcept {
    return i >= min_i && i < min_i + n && j >= min_j && j < min_j + n;
  }
  static int wrap(std::int64_t i, int n) noexcept {
    const std::int64_t m = i % n;
    return static_cast<int>(m < 0 ? m + n : m);
  }
  // storage() for a cell known to be inside: no division (the insert loop's hot path).
  std::size_t storage_inside(std::int64_t i, std::int64_t j) const noexcept {
    int si = static_cast<int>(i - min_i) + off_i, sj = static_cast<int>(j - min_j) + off_j;
    if (si >= n) si -= n;
    if (sj >= n) sj -= n;
    return static_cast<std::size_t>(sj) * static_cast<std::size_t>(n) + static_cast<std::size_t>(si);
  }
  std::size_t storage(std::int64_t i, std::int64_t j) const noexcept {
    return static_cast<std::size_t>(wrap(j, n)) * static_cast<std::size_t>(n) +
           static_cast<std::size_t>(wrap(i, n));
  }
  // The lattice cell stored at slot (si, sj): the one of the window congruent to it.
  std::int64_t lattice_of_slot(int s, std::int64_t min) const noexcept {
    return min + wrap(s - min, n);
  }
  double centre_of(std::int64_t i) const noexcept { return (static_cast<double>(i) + 0.5) * resolution; }
  // The window centred on lattice cell containing (x, y): n/2 cells below it, the rest above.
  void centre_on(double x, double y) noexcept {
    min_i = lattice(x) - n / 2;
    min_j = lattice(y) - n / 2;
    off_i = wrap(min_i, n);
    off_j = wrap(min_j, n);
  }
  int off_i = 0, off_j = 0;  // storage column/row of the window's lowest corner
};

}  // namespace tnr::mapping::detail
