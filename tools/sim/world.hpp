#pragma once
// A synthetic world for the simulator: ground (flat or a height field), boxes, planes,
// cylinders, spheres and moving people, built procedurally from a YAML description and a
// seed. Same file + same seed = the same static world (moving people may differ per pass:
// their motion has its own seed). Ray casting is what the lidar simulation needs.
#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "geometry.hpp"

namespace tnr::sim {

struct Waypoint {
  double x = 0, y = 0;
};

// How a world's ground treats the wheels when a pass does not say (outdoors: some slip), and
// how noisily the route is driven; negative: the pass's own default.
struct WorldMotion {
  double slip = 0;
  double speed_noise = -1, heading_noise = -1;
};

// A box that stands in the world for a while (an obstacle put on the route, then taken away):
// axis-aligned in the world frame, seen by casts at times in [from_s, until_s).
struct TimedBox {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  Eigen::Vector3d half_size = Eigen::Vector3d::Zero();  // m
  double from_s = -1e300, until_s = 1e300;
  double reflectivity = 0.5;
};

class World {
 public:
  // Loads config/worlds/NAME.yaml (or any path ending in .yaml). `seed` fixes the static
  // world; `motion_seed` the people's paths; `route` picks one of a world's named routes (a
  // campus's `inner` and `outer`; empty: its first, or the one `route:` of other worlds).
  // Throws config::ConfigError naming file and key.
  static World load(const std::filesystem::path& file, std::uint64_t seed, std::uint64_t motion_seed,
                    const std::string& route = {});

  // The nearest surface along the ray within [min_range, max_range] at time t (people move).
  // Surfaces are thin shells; hit.normal faces the ray's origin (the side the sensor sees:
  // outward for a hit from outside). No allocation; safe to call from several threads.
  bool cast(const Ray& ray, double t_s, double min_range, double max_range, Hit& hit) const noexcept;
  // The same answer without the grid: every primitive tested (slow; the tests' reference).
  bool cast_brute_force(const Ray& ray, double t_s, double min_range, double max_range, Hit& hit) const noexcept;
  // Terrain height and its gradient at (x, y): places the robot (z, roll, pitch) on slopes.
  double ground_height(double x, double y) const noexcept;
  Eigen::Vector2d ground_gradient(double x, double y) const noexcept;

  const std::string& name() const noexcept { return name_; }
  // The route the teach pass drives, in the world frame (metres). Starts at the first point
  // facing the second.
  const std::vector<Waypoint>& route() const noexcept { return route_; }
  const std::string& route_name() const noexcept { return route_name_; }  // empty: the world's only route
  const std::vector<std::string>& route_names() const noexcept { return route_names_; }
  const WorldMotion& motion() const noexcept { return motion_; }
  std::size_t surface_count() const noexcept;  // ground (0), static primitives, people (2 each), boxes
  std::size_t people_count() const noexcept;
  // Horizontal distance from (x, y) to the nearest static obstacle reaching into the robot's
  // height band above the local ground (0.05 to 1.5 m): the route keeps >= 0.8 m of it.
  double clearance(double x, double y) const noexcept;

  // Adds a timed box; its surface is the next after the people's (and earlier boxes'). This
  // World gets its own copy of the contents, so other copies of it are left without the box.
  // The route clearance does not count it: it is in the way on purpose.
  void add_box(const TimedBox& box);
  std::size_t box_count() const noexcept;

  // Implementation detail, public for the builders in world_*.cpp.
  struct Impl;
  std::shared_ptr<const Impl> impl;

 private:
  std::string name_;
  std::vector<Waypoint> route_;
  std::string route_name_;
  std::vector<std::string> route_names_;
  WorldMotion motion_;
};

}  // namespace tnr::sim
