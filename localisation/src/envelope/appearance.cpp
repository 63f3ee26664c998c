#include "tnr/localisation/envelope/appearance.hpp"

#include <Eigen/Eigenvalues>
#include <array>
#include <cmath>
#include <numbers>

namespace tnr::loc::envelope {
namespace {

constexpr std::array<double, 5> kRingEdgesM = {0, 5, 10, 20, 30};
constexpr std::size_t kRings = kRingEdgesM.size() - 1;
constexpr std::size_t kSectors = 8;

int ring_of(double range_xy) noexcept {
  for (std::size_t r = 0; r < kRings; ++r)
    if (range_xy < kRingEdgesM[r + 1]) return static_cast<int>(r);
  return -1;
}

std::vector<double> class_histogram(const mapping::FeatureCloud& m) {
  std::vector<double> h(mapping::kPointClassCount, 0.0);
  std::size_t n = 0;
  for (std::size_t i = 0; i < m.size(); ++i) {
    if (ring_of(m.points()[i].head<2>().norm()) < 0) continue;
    h[static_cast<std::size_t>(m.classes()[i]) % h.size()] += 1;
    ++n;
  }
  if (n) for (double& v : h) v /= static_cast<double>(n);
  return h;
}

std::vector<double> ring_sector(const mapping::FeatureCloud& m) {
  std::vector<double> h(kRings * kSectors, 0.0);
  std::size_t n = 0;
  for (const Eigen::Vector3f& p : m.points()) {
    const int r = ring_of(p.head<2>().norm());
    if (r < 0) continue;
    const double a = std::atan2(p.y(), p.x()) + std::numbers::pi;  // [0, 2 pi]
    const auto s = std::min(kSectors - 1, static_cast<std::size_t>(a / (2 * std::numbers::pi) * kSectors));
    h[static_cast<std::size_t>(r) * kSectors + s] += 1;
    ++n;
  }
  if (n) for (double& v : h) v /= static_cast<double>(n);
  return h;
}

// Per ring: share of points, then the eigenvalue features of its points' covariance
// (l1 >= l2 >= l3): linearity (l1 - l2) / l1, planarity (l2 - l3) / l1, scattering l3 / l1.
std::vector<double> geometry(const mapping::FeatureCloud& m) {
  std::array<Eigen::Vector3d, kRings> sum{};
  std::array<Eigen::Matrix3d, kRings> outer{};
  std::array<std::size_t, kRings> count{};
  for (std::size_t r = 0; r < kRings; ++r) sum[r].setZero(), outer[r].setZero();
  std::size_t n = 0;
  for (const Eigen::Vector3f& pf : m.points()) {
    const int r = ring_of(pf.head<2>().norm());
    if (r < 0) continue;
    const Eigen::Vector3d p = pf.cast<double>();
    sum[static_cast<std::size_t>(r)] += p;
    outer[static_cast<std::size_t>(r)] += p * p.transpose();
    ++count[static_cast<std::size_t>(r)];
    ++n;
  }
  std::vector<double> out;
  for (std::size_t r = 0; r < kRings; ++r) {
    out.push_back(n ? static_cast<double>(count[r]) / static_cast<double>(n) : 0.0);
    if (count[r] < 3) {
      out.insert(out.end(), {0.0, 0.0, 0.0});
      continue;
    }
    const double c = static_cast<double>(count[r]);
    const Eigen::Vector3d mean = sum[r] / c;
    const Eigen::Matrix3d cov = outer[r] / c - mean * mean.transpose();
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov, Eigen::EigenvaluesOnly);
    const Eigen::Vector3d l = es.eigenvalues().cwiseMax(0.0);  // ascending
    if (!(l(2) > 0)) {
      out.insert(out.end(), {0.0, 0.0, 0.0});
      continue;
    }
    out.push_back((l(2) - l(1)) / l(2));
    out.push_back((l(1) - l(0)) / l(2));
    out.push_back(l(0) / l(2));
  }
  return out;
}

}  // namespace

std::string_view to_string(Descriptor d) noexcept {
  switch (d) {
    case Descriptor::ClassHistogram: return "class_histogram";
    case Descriptor::RingSector: return "ring_sector";
    case Descriptor::Geometry: return "geometry";
  }
  return "?";
}

std::optional<Descriptor> descriptor_from_string(std::string_view s) noexcept {
  for (const Descriptor d : kDescriptors)
    if (s == to_string(d)) return d;
  return std::nullopt;
}

std::size_t descriptor_size(Descriptor d) noexcept {
  switch (d) {
    case Descriptor::ClassHistogram: return mapping::kPointClassCount;
    case Descriptor::RingSector: return kRings * kSectors;
    case Descriptor::Geometry: return kRings * 4;
  }
  return 0;
}

std::vector<double> describe(const mapping::FeatureCloud& local_map, Descriptor d) {
  switch (d) {
    case Descriptor::ClassHistogram: return class_histogram(local_map);
    case Descriptor::RingSector: return ring_sector(local_map);
    case Descriptor::Geometry: return geometry(local_map);
  }
  return {};
}

}  // namespace tnr::loc::envelope
