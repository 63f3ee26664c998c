#pragma once
// Class-tagged 3D points: what the elevation mapper extracts from a scan and what the ICP
// matches (seed 002 eq. 4) and the map store keeps per node. Fixed capacity, set at
// construction: push() writes in place and never allocates, so one cloud is reused per scan.
#include <Eigen/Core>
#include <cstddef>
#include <span>
#include <vector>

#include "tnr/mapping/point_class.hpp"

namespace tnr::mapping {

class FeatureCloud {
 public:
  FeatureCloud() = default;
  explicit FeatureCloud(std::size_t capacity)
      : points_(capacity), classes_(capacity), variances_(capacity) {}

  std::size_t size() const noexcept { return size_; }
  std::size_t capacity() const noexcept { return points_.size(); }
  bool empty() const noexcept { return size_ == 0; }
  void clear() noexcept { size_ = 0; }
  // Keeps the first n points (n > size(): no change).
  void truncate(std::size_t n) noexcept {
    if (n < size_) size_ = n;
  }

  // `variance`: the point's height variance in m^2 (the mapper's Kalman variance, eq. 2), used
  // for the Mahalanobis weighting of eq. (3); 0 when unknown. False when full (nothing written).
  bool push(const Eigen::Vector3f& p, PointClass c, float variance = 0.0f) noexcept {
    if (size_ == points_.size()) return false;
    points_[size_] = p;
    classes_[size_] = c;
    variances_[size_] = variance;
    ++size_;
    return true;
  }

  std::span<const Eigen::Vector3f> points() const noexcept { return {points_.data(), size_}; }
  std::span<const PointClass> classes() const noexcept { return {classes_.data(), size_}; }
  std::span<const float> variances() const noexcept { return {variances_.data(), size_}; }
  std::span<Eigen::Vector3f> points() noexcept { return {points_.data(), size_}; }
  std::span<PointClass> classes() noexcept { return {classes_.data(), size_}; }
  std::span<float> variances() noexcept { return {variances_.data(), size_}; }

  // Bytes held by the arrays (the fixed footprint).
  std::size_t footprint_bytes() const noexcept {
    return points_.size() * (sizeof(Eigen::Vector3f) + sizeof(PointClass) + sizeof(float));
  }

 private:
  std::vector<Eigen::Vector3f> points_;
  std::vector<PointClass> classes_;
  std::vector<float> variances_;
  std::size_t size_ = 0;
};

}  // namespace tnr::mapping
