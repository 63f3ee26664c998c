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
  void clear() noexcept {
    if (++generation_ == 0) {  // wrapped: really clear once in 4 billion
      std::fill(stamps_.begin(), stamps_.end(), 0u);
      generation_ = 1;
    }
    size_ = 0;
  }
  // Returns the value slot for `key`, inserting `fresh` if absent; nullptr when full.
  std::uint32_t* find_or_insert(std::uint64_t key, std::uint32_t fresh, bool& inserted) noexcept {
    inserted = false;
    if (keys_.empty()) return nullptr;
    for (std::size_t i = hash64(key) & mask_, probes = 0; probes <= mask_; i = (i + 1) & mask_, ++probes) {
      if (stamps_[i] != generation_) {
        if (2 * (size_ + 1) > keys_.size()) return nullptr;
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

// The normal of the plane fitted to `n` points (smallest-eigenvalue eigenvector of their
// covariance); false when fewer than 3 points or flat-degenerate.
bool fit_normal(const Eigen::Vector3f* const* pts, int n, Eigen::Vector3f& normal) noexcept;

}  // namespace tnr::loc::detail

namespace tnr::loc {

struct IcpTarget::Impl {
  IcpConfig config;
  std::vector<Eigen::Vector3f> points;   // kept points, grouped by class bucket
  std::vector<Eigen::Vector3f> normals;  // unit
  std::vector<float> variances;
  std::vector<mapping::PointClass> classes;
  // Bucket b holds [offset[b], offset[b+1]); class-aware: bucket = class index, else bucket 0.
  std::array<std::size_t, mapping::kPointClassCount + 1> offset{};
  std::array<detail::CloudAdaptor, mapping::kPointClassCount> adaptors{};
  std::array<std::unique_ptr<detail::KdTree>, mapping::kPointClassCount> trees;
  std::size_t size = 0;
  bool ready = false;
};

}  // namespace tnr::loc
