#include "height_intervals.hpp"

namespace tnr::mapping::detail {

std::uint8_t add_to_full_intervals(Interval* iv, std::uint8_t count, int k, float z) noexcept {
  // Candidates: every existing gap, plus the two gaps the new point would open (z lies between
  // intervals k-1 and k, farther than the join distance from both).
  float best = 3.4e38f;
  int best_at = -1;  // merge existing pair (best_at, best_at+1); -2: z joins k-1; -3: z joins k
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

}  // namespace tnr::mapping::detail
