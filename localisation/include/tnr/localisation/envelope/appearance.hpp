#pragma once
// The appearance descriptor a of a node's local map (seed 001, eq. 1: the seed's visual
// bag of words, here for a LiDAR map). Three candidates, compared on held-out routes in
// docs/envelope.md; every component is a share in [0, 1], so one length scale l_a fits all.
#include <cstddef>
#include <optional>
#include <string_view>
#include <vector>

#include "tnr/mapping/feature_cloud.hpp"

namespace tnr::loc::envelope {

enum class Descriptor {
  ClassHistogram,  // the share of points in each elevation class (seed 002's classes): 6
  RingSector,      // the share of points in 4 range rings x 8 azimuth sectors: 32
  Geometry,        // per range ring: its share of points, linearity, planarity, scattering: 16
};
inline constexpr std::size_t kDescriptorCount = 3;
inline constexpr Descriptor kDescriptors[kDescriptorCount] = {Descriptor::ClassHistogram, Descriptor::RingSector,
                                                              Descriptor::Geometry};

std::string_view to_string(Descriptor d) noexcept;
std::optional<Descriptor> descriptor_from_string(std::string_view s) noexcept;
std::size_t descriptor_size(Descriptor d) noexcept;

// `local_map`: the node's points in its own frame (the sensor at the origin). Points farther
// than the outer ring (30 m) are left out. An empty map gives all zeros.
std::vector<double> describe(const mapping::FeatureCloud& local_map, Descriptor d);

}  // namespace tnr::loc::envelope
