// Seeded draws and route-aware placement for the world builders.
#include "world_build.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace tnr::sim {

Range read_range(config::Section& s, std::string_view key, double lo, double hi) {
  if (!s.has(key)) s.error(key, "missing; expected a number or {min, max}");
  // A scalar reads as a fixed value; a mapping as a range. Probe the mapping form first.
  try {
    if (auto child = s.optional_child(key)) {
      Range r{child->real("min", std::nullopt, lo, hi), child->real("max", std::nullopt, lo, hi)};
      child->finish();
      if (r.lo > r.hi) child->error("max", "expected max >= min");
      return r;
    }
  } catch (const config::ConfigError& e) {
    if (std::string(e.what()).find("expected a mapping") == std::string::npos) throw;
  }
  const double v = s.real(key, std::nullopt, lo, hi);
  return {v, v};
}

WorldBuilder::WorldBuilder(World::Impl& impl, const std::vector<std::vector<Waypoint>>& routes, std::uint64_t seed,
                           double keep_clear)
    : impl_(impl), routes_(routes), rng_(seed), keep_clear_(keep_clear) {
  for (const std::vector<Waypoint>& route : routes) {
    for (std::size_t i = 0; i + 1 < route.size(); ++i) {
      const Eigen::Vector2d a(route[i].x, route[i].y), b(route[i + 1].x, route[i + 1].y);
      const int steps = std::max(1, static_cast<int>(std::ceil((b - a).norm() / 0.2)));
      for (int k = 0; k <= steps; ++k) {
        const Eigen::Vector2d p = a + (b - a) * (static_cast<double>(k) / steps);
        samples_.emplace_back(p.x(), p.y(), impl.ground.height(p.x(), p.y()));
      }
    }
    if (route.size() == 1) samples_.emplace_back(route[0].x, route[0].y, impl.ground.height(route[0].x, route[0].y));
  }
}

double WorldBuilder::uniform(double lo, double hi) noexcept {
  const double u = static_cast<double>(rng_() >> 11) * 0x1.0p-53;
  return lo + (hi - lo) * u;
}

int WorldBuilder::integer(const Range& r) noexcept {
  const auto lo = static_cast<long long>(std::ceil(r.lo)), hi = static_cast<long long>(std::floor(r.hi));
  if (hi <= lo) return static_cast<int>(lo);
  return static_cast<int>(lo + static_cast<long long>(rng_() % static_cast<std::uint64_t>(hi - lo + 1)));
}

double WorldBuilder::route_distance(const Primitive& p) const noexcept {
  double best = std::numeric_limits<double>::infinity();
  for (const Eigen::Vector3d& q : samples_)
    best = std::min(best, footprint_distance(p, q.x(), q.y(), q.z() + kRobotBandLow, q.z() + kRobotBandHigh));
  return best;
}

bool WorldBuilder::add(const Primitive& p, bool check) {
  // 1 cm of margin covers the route between two samples 0.2 m apart.
  if (check && route_distance(p) < keep_clear_ + 0.01) return false;
  Primitive q = p;
  q.surface = static_cast<std::uint32_t>(impl_.prims.size() + 1);
  impl_.prims.push_back(q);
  return true;
}

}  // namespace tnr::sim
