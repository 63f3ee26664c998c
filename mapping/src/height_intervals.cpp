#include "height_intervals.hpp"

namespace tnr::mapping::detail {

std::uint8_t add_to_intervals(Interval* iv, std::uint8_t count, int capacity, float z, float join) noexcept {
  // Find the first interval whose top (extended by the join distance) reaches z.
  int k = 0;
  while (k < count && iv[k].hi + join < z) ++k;
  if (k < count && iv[k].lo - join <= z) {
    // Inside or close enough: extend, then absorb neighbours the extension brought within reach.
    if (z < iv[k].lo) iv[k].lo = z;
    if (z > iv[k].hi) iv[k].hi = z;
    int n = count;
    if (k > 0 && iv[k].lo - iv[k - 1].hi < join) {
      iv[k - 1].hi = iv[k].hi;
      for (int m = k; m + 1 < n; ++m) iv[m] = iv[m + 1];
      --n;
      --k;
    }
    if (k + 1 < n && iv[k + 1].lo - iv[k].hi < join) {
      iv[k].hi = iv[k + 1].hi;
      for (int m = k + 1; m + 1 < n; ++m) iv[m] = iv[m + 1];
      --n;
    }
    return static_cast<std::uint8_t>(n);
  }
  // A new interval at position k.
  if (count < capacity) {
    for (int m = count; m > k; --m) iv[m] = iv[m - 1];
    iv[k] = {z, z};
    return static_cast<std::uint8_t>(count + 1);
  }
  // Full: of the count+1 intervals we would have, merge the adjacent pair with the smallest gap.
  // Candidates: every existing gap, plus the two gaps the new point would open.
  float best = 3.4e38f;
  int best_at = -1;  // merge existing pair (best_at, best_at+1); -2: new point joins k-1; -3: joins k
  for (int m = 0; m + 1 < count; ++m) {
    const float g = iv[m + 1].lo - iv[m].hi;
    if (g < best) best = g, best_at = m;
  }
  if (k > 0 && z - iv[k - 1].hi < best) best = z - iv[k - 1].hi, best_at = -2;
  if (k < count && iv[k].lo - z < best) best = iv[k].lo - z, best_at = -3;
  if (best_at == -2) {
    iv[k - 1].hi = z;
    return count;
  }
  if (best_at == -3) {
    iv[k].lo = z;
    return count;
  }
  // Merge (best_at, best_at + 1), then insert the new interval where it belongs.
  iv[best_at].hi = iv[best_at + 1].hi;
  for (int m = best_at + 1; m + 1 < count; ++m) iv[m] = iv[m + 1];
  const int n = count - 1;
  int pos = 0;
  while (pos < n && iv[pos].hi < z) ++pos;
  for (int m = n; m > pos; --m) iv[m] = iv[m - 1];
  iv[pos] = {z, z};
  return count;
}

LargestGap largest_gap(const Interval* iv, std::uint8_t count) noexcept {
  LargestGap g;
  for (int m = 0; m + 1 < count; ++m) {
    const float s = iv[m + 1].lo - iv[m].hi;
    if (s > g.size) g = {s, m};
  }
  return g;
}

LargestGap lowest_gap_over(const Interval* iv, std::uint8_t count, float min_gap) noexcept {
  for (int m = 0; m + 1 < count; ++m) {
    const float s = iv[m + 1].lo - iv[m].hi;
    if (s > min_gap) return {s, m};
  }
  return {};
}

}  // namespace tnr::mapping::detail
