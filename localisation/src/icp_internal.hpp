#pragma once
// Internals shared by the ICP's translation units: RNG, the target's layout, a fixed-capacity
// cell hash (source normals, voxel grid).
#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <memory>
#include <nanoflann.hpp>
#include <vector>

#include "tnr/localisation/icp.hpp"

namespace tnr::loc::detail {

// splitmix64: small, fast, deterministic across platforms.
struct Rng {
  std::uint64_t state;
  explicit Rng(std::uint64_t seed) noexcept : state(seed * 0x9E3779B97F4A7C15ull + 0x632BE59BD9B4E019ull) {}
  std::uint64_t next() noexcept {
    std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  double uniform() noexcept { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
};

inline std::uint64_t mix_seed(std::uint64_t a, std::uint64_t b) noexcept {
  Rng r(a ^ (b * 0xD1B54A32D192ED03ull));
  return r.next();
}

// Bernoulli keep-test with probability `fraction` (1: always).
inline std::uint64_t keep_threshold(double fraction) noexcept {
  if (!(fraction < 1.0)) return ~0ull;
  if (!(fraction > 0.0)) return 0;
  return static_cast<std::uint64_t>(fraction * 18446744073709551615.0);
}

// Points of one class, contiguous; nanoflann reads them through this adaptor.
struct CloudAdaptor {
  const Eigen::Vector3f* pts = nullptr;
  std::size_t n = 0;
  std::size_t kdtree_get_point_count() const { return n; }
  float kdtree_get_pt(std::size_t i, std::size_t d) const { return pts[i][static_cast<Eigen::Index>(d)]; }
  template <class B>
  bool kdtree_get_bbox(B&) const {
    return false;
  }
};
using KdTree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, CloudAdaptor>, CloudAdaptor, 3,
                                                   std::uint32_t>;

// The nearest and second-nearest neighbours no farther than a bound (squared distances). nanoflann
// prunes every branch beyond the bound from the start instead of after the first leaf. The gap
// between the two lets the next iteration keep the pair without searching: a query that moved
// by less than (d2 - d1) / 2 still has the same nearest (see Icp::align).
struct BoundedNearestTwo {
  static constexpr std::uint32_t kNone = 0xFFFFFFFFu;
  float best2, second2;
  std::uint32_t best = kNone, second = kNone;
  explicit BoundedNearestTwo(float max_d2) noexcept : best2(max_d2), second2(max_d2) {}
  // Known points (indices in the searched tree) and their squared distances: upper bounds that
  // prune the search from its first node (the last iteration's pair is usually still nearest).
  void seed(std::uint32_t i, float d2) noexcept {
    if (i != kNone && i != best && i != second) consider(d2, i);
  }
  std::size_t size() const noexcept { return best == kNone ? 0 : 1; }
  bool full() const noexcept { return true; }  // worstDist() bounds the search throughout
  bool addPoint(float d2, std::uint32_t i) noexcept {
    if (i != best && i != second) consider(d2, i);  // a seeded point is met again in the tree
    return true;
  }
  bool found() const noexcept { return best != kNone; }
  float worstDist() const noexcept { return second2; }

 private:
  void consider(float d2, std::uint32_t i) noexcept {
    if (d2 < best2) {
      second2 = best2, second = best;
      best2 = d2, best = i;
    } else if (d2 < second2) {
      second2 = d2, second = i;
    }
  }
};

// A cell key from integer coordinates (21 bits each).
inline std::uint64_t cell_key(std::int64_t ix, std::int64_t iy, std::int64_t iz) noexcept {
  constexpr std::int64_t off = 1 << 20;
  const auto c = [](std::int64_t v) { return static_cast<std::uint64_t>(std::clamp<std::int64_t>(v + off, 0, (1 << 21) - 1)); };
  return (c(ix) << 42) | (c(iy) << 21) | c(iz);
}
inline std::uint64_t hash64(std::uint64_t k) noexcept {
  k ^= k >> 33;
  k *= 0xff51afd7ed558ccdull;
  k ^= k >> 33;
  k *= 0xc4ceb9fe1a85ec53ull;
  return k ^ (k >> 33);
}

// Open-addressing table key -> slot index, capacity fixed; cleared in O(1) by a generation stamp.
class CellHash {
 public:
  void reserve(std::size_t max_entries) {
    std::size_t cap = 16;
    while (cap < 2 * max_entries) cap <<= 1;
    keys_.assign(cap, 0);
    values_.assign(cap, 0);
    stamps_.assign(cap, 0);
    mask_ = cap - 1;
  }
  // Empties the table. `expected_entries` (> 0) shrinks the probed part of the table to about
  // twice that, so a small cloud touches a few cache-resident slots instead of the whole
  // capacity (the stamps outside the active part are stale and simply ignored later).
  void clear(std::size_t expected_entries = 0) noexcept {
    if (++generation_ == 0) {  // wrapped: really clear once in 4 billion
      std::fill(stamps_.begin(), stamps_.end(), 0u);
      generation_ = 1;
    }
    size_ = 0;
    std::size_t cap = keys_.size();
    if (expected_entries > 0) {
      std::size_t want = 16;
      while (want < 2 * expected_entries && want < keys_.size()) want <<= 1;
      cap = std::min(cap, want);
    }
    mask_ = cap == 0 ? 0 : cap - 1;
  }
  // Returns the value slot for `key`, inserting `fresh` if absent; nullptr when full.
  std::uint32_t* find_or_insert(std::uint64_t key, std::uint32_t fresh, bool& inserted) noexcept {
    inserted = false;
    if (keys_.empty()) return nullptr;
    for (std::size_t i = hash64(key) & mask_, probes = 0; probes <= mask_; i = (i + 1) & mask_, ++probes) {
      if (stamps_[i] != generation_) {
        if (2 * (size_ + 1) > mask_ + 1) return nullptr;
        stamps_[i] = generation_;
        keys_[i] = key;
        values_[i] = fresh;
        ++size_;
        inserted = true;
        return &values_[i];
      }
      if (keys_[i] == key) return &values_[i];
    }
    return nullptr;
  }
  const std::uint32_t* find(std::uint64_t key) const noexcept {
    if (keys_.empty()) return nullptr;
    for (std::size_t i = hash64(key) & mask_, probes = 0; probes <= mask_; i = (i + 1) & mask_, ++probes) {
      if (stamps_[i] != generation_) return nullptr;
      if (keys_[i] == key) return &values_[i];
    }
    return nullptr;
  }

 private:
  std::vector<std::uint64_t> keys_;
  std::vector<std::uint32_t> values_;
  std::vector<std::uint32_t> stamps_;
  std::size_t mask_ = 0, size_ = 0;
  std::uint32_t generation_ = 1;
};

// Second moments of a neighbourhood, accumulated relative to the query point (small numbers,
// so float sums are exact enough and no neighbour list is stored).
struct Moments {
  int n = 0;
  Eigen::Vector3f sum = Eigen::Vector3f::Zero();
  Eigen::Matrix3f outer = Eigen::Matrix3f::Zero();
  void add(const Eigen::Vector3f& d) noexcept {
    ++n;
    sum += d;
    outer.noalias() += d * d.transpose();
  }
};

// What a neighbourhood says about the surface: its plane normal (for point-to-plane and the
// normal-angle filter) and its GICP covariance. A spinning lidar samples a surface in rings; a
// neighbourhood that holds one ring (a line) has an ill-defined normal that tilts about the ring,
// and that tilt travels with the sensor and pulls registrations towards "no motion". So a
// neighbourhood is only used when it is spread in two directions (middle / largest eigenvalue at
// least min_spread) and, for a normal, also flat (smallest / middle at most max_flatness).
struct GeometryLimits {
  int min_points = 3;               // fewer: neither normal nor covariance
  int full_neighbourhood = 0;       // fewer points (knn: short of k) ...
  float partial_min_spread = 0.0f;  // ... give a normal only at this middle / largest eigenvalue
  float min_spread = 0.0f;
  float max_flatness = 1.0f;
};
struct Geometry {
  Eigen::Vector3f normal = Eigen::Vector3f::Zero();  // unit; zero when has_normal is false
  Eigen::Matrix3f cov = Eigen::Matrix3f::Zero();     // GICP covariance (plane-regularised)
  bool has_normal = false;
  bool has_cov = false;
};
// Inverse of a symmetric positive definite 3x3 matrix by its cofactors (half the work of a
// general inverse; the GICP weight of every pair, every iteration).
inline Eigen::Matrix3d symmetric_inverse(const Eigen::Matrix3d& S) noexcept {
  const double a = S(0, 0), b = S(0, 1), c = S(0, 2), d = S(1, 1), e = S(1, 2), f = S(2, 2);
  const double A00 = d * f - e * e, A01 = c * e - b * f, A02 = b * e - c * d;
  const double inv_det = 1.0 / (a * A00 + b * A01 + c * A02);
  Eigen::Matrix3d W;
  W(0, 0) = A00 * inv_det;
  W(0, 1) = W(1, 0) = A01 * inv_det;
  W(0, 2) = W(2, 0) = A02 * inv_det;
  W(1, 1) = (a * f - c * c) * inv_det;
  W(1, 2) = W(2, 1) = (b * c - a * e) * inv_det;
  W(2, 2) = (a * d - b * b) * inv_det;
  return W;
}

// small_gicp's plane regularisation: the covariance's eigenvalues replaced by (1e-3, 1, 1), i.e.
// a unit disc in the fitted plane, 1e-3 thick along the normal.
inline constexpr float kGicpPlaneEpsilon = 1e-3f;
Geometry analyse(const Moments& m, const GeometryLimits& limits) noexcept;

// Neighbourhoods of a cloud through a cell hash of side `radius`: every point within the radius
// of p lies in the 27 cells around p's cell. The pass goes cell by cell: the 27 cells are looked
// up once for all the points of a cell and their points copied into one contiguous block (as
// arrays of x, y, z, so the distances vectorise), which each point then scans; a per-point
// lookup cost more than the distances, and half-radius cells with a second ring were slower
// (the 10th neighbour of a 0.25 m voxel cloud is often beyond half a metre). Exact. Fixed
// capacity: reserve() once, then build() and visit without allocating (a kd-tree would).
class NeighbourhoodIndex {
 public:
  void reserve(std::size_t capacity) {
    cells_.reserve(capacity);
    next_.resize(capacity);
    occupied_.resize(capacity);
    block_x_.resize(capacity);
    block_y_.resize(capacity);
    block_z_.resize(capacity);
    block_d2_.resize(capacity);
    block_idx_.resize(capacity);
  }
  bool reserved() const noexcept { return !next_.empty(); }
  // k > 0: for the k nearest within the radius (k <= 32); k == 0: for all within it.
  void build(const Eigen::Vector3f* pts, std::size_t n, float radius, int k) noexcept;
  // Calls f(i, moments) for every point i with wanted[i] != 0 (wanted == nullptr: all), with
  // the moments of its neighbourhood.
  template <class F>
  void for_each_neighbourhood(const std::uint8_t* wanted, F&& f) const noexcept;

 private:
  std::int64_t coord(float v) const noexcept { return static_cast<std::int64_t>(std::floor(v * inv_)); }
  // Copies the points of the 27 cells around p's cell into the block; returns their count.
  std::size_t gather(const Eigen::Vector3f& p) const noexcept;
  Moments knn_in_block(const Eigen::Vector3f& p, std::size_t count) const noexcept;
  Moments radius_in_block(const Eigen::Vector3f& p, std::size_t count) const noexcept;
  CellHash cells_;
  std::vector<std::uint32_t> next_;
  std::vector<std::uint32_t> occupied_;  // per cell in order of creation: its list's head
  mutable std::vector<float> block_x_, block_y_, block_z_, block_d2_;
  mutable std::vector<std::uint32_t> block_idx_;
  const Eigen::Vector3f* pts_ = nullptr;
  std::size_t n_ = 0, n_cells_ = 0;
  float inv_ = 1.0f, r2_ = 1.0f;
  int k_ = 0;
};

template <class F>
void NeighbourhoodIndex::for_each_neighbourhood(const std::uint8_t* wanted, F&& f) const noexcept {
  constexpr std::uint32_t kNone = 0xFFFFFFFFu;
  for (std::size_t c = 0; c < n_cells_; ++c) {
    const std::uint32_t head = occupied_[c];
    bool any = wanted == nullptr;
    for (std::uint32_t i = head; !any && i != kNone; i = next_[i]) any = wanted[i] != 0;
    if (!any) continue;
    const std::size_t count = gather(pts_[head]);
    for (std::uint32_t i = head; i != kNone; i = next_[i])
      if (!wanted || wanted[i]) f(i, k_ == 0 ? radius_in_block(pts_[i], count) : knn_in_block(pts_[i], count));
  }
}

}  // namespace tnr::loc::detail

namespace tnr::loc {

struct IcpTarget::Impl {
  IcpConfig config;
  std::vector<Eigen::Vector3f> points;   // kept points, grouped by bucket (a point may be in several)
  std::vector<Eigen::Vector3f> normals;  // unit, or zero where the neighbourhood gave none
  std::vector<Eigen::Matrix3f> covs;     // GICP covariances (metric gicp only)
  std::vector<float> variances;
  std::vector<mapping::PointClass> classes;
  // Bucket b holds [offset[b], offset[b+1]): the target points a source point of bucket b may
  // match (see match_bucket / bucket_accepts in icp.cpp); not class-aware: everything in bucket 0.
  std::array<std::size_t, mapping::kPointClassCount + 1> offset{};
  std::array<detail::CloudAdaptor, mapping::kPointClassCount> adaptors{};
  std::array<std::unique_ptr<detail::KdTree>, mapping::kPointClassCount> trees;
  std::size_t size = 0;
  bool ready = false;
  // Names this build of the target, distinct across every IcpTarget of the process: an Icp
  // keeps its correspondence facts (nearest target points, icp.cpp's Partner) while the target
  // it searched is the same build, so its next align() on that target starts from them.
  std::uint64_t build_id = 0;
};

}  // namespace tnr::loc
