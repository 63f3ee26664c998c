#pragma once
// Helpers shared by the world builders (world_<kind>.cpp): seeded draws, ranges read from the
// YAML, and adding obstacles only where they leave the route clear.
#include <cstdint>
#include <optional>
#include <random>
#include <vector>

#include "tnr/config/config_file.hpp"
#include "world_impl.hpp"

namespace tnr::sim {

struct Range {
  double lo = 0, hi = 0;
};

// A `{min: a, max: b}` mapping with lo <= a <= b <= hi; a plain number means min = max.
Range read_range(config::Section& s, std::string_view key, double lo, double hi);

class WorldBuilder {
 public:
  // `routes`: every route of the world (a campus has two); obstacles keep clear of them all.
  WorldBuilder(World::Impl& impl, const std::vector<std::vector<Waypoint>>& routes, std::uint64_t seed, double keep_clear);

  // Draws. std::mt19937_64's sequence is fixed by the standard; the distributions are not,
  // so the mapping to doubles is written out: the same seed gives the same world anywhere.
  double uniform(double lo, double hi) noexcept;
  double uniform(const Range& r) noexcept { return uniform(r.lo, r.hi); }
  int integer(const Range& r) noexcept;  // uniform integer in [lo, hi]
  bool chance(double p) noexcept { return uniform(0, 1) < p; }

  // Adds the primitive when it keeps `keep_clear` from every point of the route (always when
  // !check); returns whether it was added.
  bool add(const Primitive& p, bool check = true);
  double route_distance(const Primitive& p) const noexcept;
  double keep_clear() const noexcept { return keep_clear_; }

  // Places `count` obstacles made by `make()` (which draws its own position and returns
  // nullopt for a spot it rejects itself), retrying those refused up to 50 times each; returns
  // how many were placed.
  template <class Make>
  int scatter(int count, Make make) {
    int placed = 0;
    for (int tries = 0; placed < count && tries < 50 * count; ++tries) {
      const std::optional<Primitive> p = make();
      placed += p && add(*p) ? 1 : 0;
    }
    return placed;
  }
  World::Impl& impl() noexcept { return impl_; }
  const std::vector<std::vector<Waypoint>>& routes() const noexcept { return routes_; }

 private:
  World::Impl& impl_;
  std::vector<std::vector<Waypoint>> routes_;
  std::vector<Eigen::Vector3d> samples_;  // route points every 0.2 m, with the ground height
  std::mt19937_64 rng_;
  double keep_clear_;
};

// The builders, one per world kind. Each reads its own section (already a child of the root).
void build_hallway(config::Section& s, WorldBuilder& b);
void build_terrace(config::Section& s, WorldBuilder& b);
void build_forest(config::Section& s, WorldBuilder& b);
void build_underpass(config::Section& s, WorldBuilder& b);
void build_loop(config::Section& s, WorldBuilder& b);
void build_campus(config::Section& s, WorldBuilder& b);

}  // namespace tnr::sim
