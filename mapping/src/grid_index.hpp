#pragma once
// Grid indexing of the elevation map: map-frame metres <-> the global cell lattice <-> storage.
//
// The lattice is fixed in the map frame (cell (i, j) covers [i r, (i+1) r) x [j r, (j+1) r)), so
// a point always falls into the same lattice cell however the grid moved. The grid is a window
// of n x n consecutive lattice cells; lattice cell (i, j) is stored at (i mod n, j mod n). That
// is grid_map's circular buffer: moving the window changes which lattice cell a storage slot
// stands for without copying anything; only the slots that left need clearing.
//
// The per-point and per-cell paths (insert, classify) avoid integer division and libm's floor:
// a 64-bit idiv costs tens of cycles, and without SSE4.1 (the baseline x86-64 ISA) std::floor
// is a call.
#include <cmath>
#include <cstddef>
#include <cstdint>

namespace tnr::mapping::detail {

struct GridIndex {
  double resolution = 0.1;
  double inv_resolution = 10.0;
  int n = 0;               // cells per side
  double inv_n = 1.0;      // 1 / n, for the division-free slot -> (column, row)
  std::int64_t min_i = 0;  // lattice index of the window's lowest column (x)
  std::int64_t min_j = 0;  // ... and row (y)
  int off_i = 0, off_j = 0;  // storage column/row of the window's lowest corner

  // floor(f) for |f| < 1e15: truncate, then step down for negative non-integers.
  static std::int64_t floor_to_int(double f) noexcept {
    const auto t = static_cast<std::int64_t>(f);
    return t - (static_cast<double>(t) > f ? 1 : 0);
  }
  // Far-off or non-finite coordinates map to a lattice index no window contains.
  std::int64_t lattice(double v) const noexcept {
    const double f = v * inv_resolution;
    return f > -1e15 && f < 1e15 ? floor_to_int(f) : std::int64_t{1} << 62;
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

  // A slot's storage column and row and its window column and row (0..n-1 from the lowest
  // corner), without dividing: the double quotient is off by at most one for slot < 2^32.
  struct SlotPos {
    int si, sj;    // storage column, row
    int col, row;  // window column, row
  };
  SlotPos position(std::size_t slot) const noexcept {
    int sj = static_cast<int>(static_cast<double>(slot) * inv_n);
    const auto un = static_cast<std::size_t>(n);
    if (static_cast<std::size_t>(sj) * un > slot) --sj;
    else if (static_cast<std::size_t>(sj + 1) * un <= slot) ++sj;
    const int si = static_cast<int>(slot - static_cast<std::size_t>(sj) * un);
    int col = si - off_i, row = sj - off_j;
    if (col < 0) col += n;
    if (row < 0) row += n;
    return {si, sj, col, row};
  }
  // The storage columns and row offsets (row * n) of the (2r+1)^2 window neighbourhood of
  // position p, -1 where outside the window: neighbour (dx, dy) is row_base[dy + r] +
  // col[dx + r]. One wrap per row and per column instead of one per neighbour.
  void neighbourhood(const SlotPos& p, int r, std::ptrdiff_t* row_base, std::ptrdiff_t* col) const noexcept {
    for (int d = -r; d <= r; ++d) {
      const int c = p.col + d, w = p.row + d;
      int si = p.si + d, sj = p.sj + d;
      si += si < 0 ? n : (si >= n ? -n : 0);
      sj += sj < 0 ? n : (sj >= n ? -n : 0);
      col[d + r] = c >= 0 && c < n ? si : -1;
      row_base[d + r] = w >= 0 && w < n ? static_cast<std::ptrdiff_t>(sj) * n : -1;
    }
  }
  // The lattice index of the column / row of position p.
  std::int64_t lattice_i(const SlotPos& p) const noexcept { return min_i + p.col; }
  std::int64_t lattice_j(const SlotPos& p) const noexcept { return min_j + p.row; }
};

}  // namespace tnr::mapping::detail
