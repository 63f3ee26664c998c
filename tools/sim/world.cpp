// World: loading a world file, and the ray cast that the lidar simulation calls per firing.
#include "world.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "tnr/config/config_file.hpp"
#include "tnr/config_dir.hpp"
#include "world_build.hpp"
#include "world_impl.hpp"

namespace tnr::sim {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

std::filesystem::path resolve(const std::filesystem::path& file) {
  if (file.extension() == ".yaml") return file;
  return tnr::tools::find_config_dir() / "worlds" / (file.string() + ".yaml");  // docs/deploy.md's rule
}

Ground read_ground(config::Section& s, WorldBuilder& b) {
  Ground g;
  const std::string type = s.choice("type", "flat", {"flat", "ramp", "hills"});
  g.base = s.real("height", 0.0, -100, 100);
  g.reflectivity = s.real("reflectivity", 0.3, 0, 1);
  if (type == "ramp") {
    g.type = Ground::Type::ramp;
    g.origin_x = s.real("origin_x", 0.0, -1e4, 1e4);
    g.origin_y = s.real("origin_y", 0.0, -1e4, 1e4);
    const double heading = s.real("heading_deg", 0.0, -360, 360) * kDeg;
    g.cos_h = std::cos(heading), g.sin_h = std::sin(heading);
    g.start = s.real("start", 0.0, -1e4, 1e4);
    g.slope = std::tan(b.uniform(read_range(s, "slope_deg", -30, 30)) * kDeg);
    g.length = s.real("length", std::nullopt, 0, 1e3);
  } else if (type == "hills") {
    g.type = Ground::Type::hills;
    const Range amplitude = read_range(s, "amplitude", 0, 10);
    const Range wavelength = read_range(s, "wavelength", 1, 1e3);
    const int count = static_cast<int>(s.integer("waves", 3, 1, static_cast<std::int64_t>(g.waves.size())));
    for (int i = 0; i < count; ++i) {
      Ground::Wave& w = g.waves[static_cast<std::size_t>(i)];
      const double k = 2 * std::numbers::pi / b.uniform(wavelength), dir = b.uniform(0, 2 * std::numbers::pi);
      w.a = b.uniform(amplitude) / count;
      w.kx = k * std::cos(dir), w.ky = k * std::sin(dir), w.phase = b.uniform(0, 2 * std::numbers::pi);
    }
  }
  s.finish();
  g.prepare();
  return g;
}

// People walk inside a region on straight back-and-forth paths or rectangular loops.
void read_people(config::Section& s, World::Impl& impl, std::uint64_t motion_seed) {
  const std::vector<std::vector<Waypoint>> none;
  WorldBuilder m(impl, none, motion_seed, 0.0);  // a separate stream: people may differ per pass
  const int count = m.integer(read_range(s, "count", 0, 100));
  const Range speed = read_range(s, "speed", 0.1, 3), path = read_range(s, "path_length", 1, 200);
  const double loop_probability = s.real("loop_probability", 0.5, 0, 1);
  const double reflectivity = s.real("reflectivity", 0.4, 0, 1);
  config::Section region = s.child("region");
  const double x0 = region.real("x0", std::nullopt, -1e4, 1e4), x1 = region.real("x1", std::nullopt, -1e4, 1e4);
  const double y0 = region.real("y0", std::nullopt, -1e4, 1e4), y1 = region.real("y1", std::nullopt, -1e4, 1e4);
  region.finish();
  s.finish();
  const auto inside = [&](Eigen::Vector2d p) { return Eigen::Vector2d(std::clamp(p.x(), x0, x1), std::clamp(p.y(), y0, y1)); };
  for (int i = 0; i < count; ++i) {
    Person p;
    p.speed = m.uniform(speed);
    p.reflectivity = reflectivity;
    const Eigen::Vector2d start(m.uniform(x0, x1), m.uniform(y0, y1));
    const double heading = m.uniform(0, 2 * std::numbers::pi), len = m.uniform(path);
    const Eigen::Vector2d dir(std::cos(heading), std::sin(heading)), side(-dir.y(), dir.x());
    p.loop = m.chance(loop_probability);
    p.corners[0] = start;
    if (p.loop) {
      const double w = 0.25 * len * m.uniform(0.5, 1.5);
      p.corners[1] = inside(start + dir * (0.5 * len - w));
      p.corners[2] = inside(p.corners[1] + side * w);
      p.corners[3] = inside(start + side * w);
      p.corner_count = 4;
    } else {
      p.corners[1] = inside(start + dir * len);
      p.corner_count = 2;
    }
    p.phase = m.uniform(0, p.path_length());
    p.radius = m.uniform(0.18, 0.26);
    p.body_height = m.uniform(1.35, 1.55);
    impl.people.push_back(p);
  }
}

}  // namespace

namespace {

std::vector<Waypoint> read_waypoints(config::Section& s, const char* key) {
  std::vector<Waypoint> route;
  for (config::Section& wp : s.list(key)) {
    route.push_back({wp.real("x", std::nullopt, -1e4, 1e4), wp.real("y", std::nullopt, -1e4, 1e4)});
    wp.finish();
  }
  if (route.size() < 2) s.error(key, "expected at least 2 waypoints");
  return route;
}

}  // namespace

World World::load(const std::filesystem::path& file_in, std::uint64_t seed, std::uint64_t motion_seed,
                  const std::string& route) {
  const std::filesystem::path file = resolve(file_in);
  config::ConfigFile cfg = config::ConfigFile::load(file);
  config::Section& root = cfg.root();
  World w;
  auto impl = std::make_shared<Impl>();
  w.name_ = root.text("name", std::nullopt);
  const std::string kind =
      root.choice("kind", std::nullopt, {"hallway", "terrace", "forest", "underpass", "loop", "campus"});
  // One `route:`, or named `routes:` (each {name, waypoints}); obstacles keep clear of all.
  std::vector<std::vector<Waypoint>> routes;
  if (root.has("routes")) {
    for (config::Section& r : root.list("routes")) {
      w.route_names_.push_back(r.text("name", std::nullopt));
      routes.push_back(read_waypoints(r, "waypoints"));
      r.finish();
    }
    std::size_t pick = 0;
    while (!route.empty() && pick < routes.size() && w.route_names_[pick] != route) ++pick;
    if (pick == routes.size()) {
      std::string names;
      for (const std::string& n : w.route_names_) names += (names.empty() ? "" : ", ") + n;
      root.error("routes", "no route named \"" + route + "\" (this world's: " + names + ")");
    }
    w.route_ = routes[pick];
    w.route_name_ = w.route_names_[pick];
  } else {
    if (!route.empty()) root.error("route", "this world has one route, not named routes (asked for \"" + route + "\")");
    routes.push_back(read_waypoints(root, "route"));
    w.route_ = routes.front();
  }
  const double keep_clear = root.real("keep_clear", 1.0, 0.8, 10);

  {
    // The ground first: the builders place things on it and check clearance above it.
    const std::vector<std::vector<Waypoint>> none;
    WorldBuilder gb(*impl, none, seed ^ 0x67726f756e64ull, 0.0);
    config::Section ground = root.child("ground");
    impl->ground = read_ground(ground, gb);
  }
  WorldBuilder builder(*impl, routes, seed, keep_clear);
  config::Section body = root.child(kind);
  if (kind == "hallway") build_hallway(body, builder);
  else if (kind == "terrace") build_terrace(body, builder);
  else if (kind == "forest") build_forest(body, builder);
  else if (kind == "underpass") build_underpass(body, builder);
  else if (kind == "loop") build_loop(body, builder);
  else build_campus(body, builder);
  body.finish();
  if (auto people = root.optional_child("people")) read_people(*people, *impl, motion_seed);
  if (auto m = root.optional_child("motion")) {
    w.motion_.slip = m->real("slip", 0.0, 0.0, 0.5);
    w.motion_.speed_noise = m->real("speed_noise", -1.0, -1.0, 0.5);
    w.motion_.heading_noise = m->real("heading_noise", -1.0, -1.0, 0.5);
    m->finish();
  }
  root.finish();

  std::uint32_t surface = static_cast<std::uint32_t>(impl->prims.size() + 1);
  for (Person& p : impl->people) p.surface = surface, surface += 2;
  impl->grid.build(impl->prims);
  w.impl = std::move(impl);
  return w;
}

bool World::Impl::cast(const Ray& ray, double t_s, double min_range, double max_range, Hit& hit,
                       bool brute) const noexcept {
  const Eigen::Vector3d& o = ray.origin;
  const Eigen::Vector3d& d = ray.direction;
  double best = max_range;
  Eigen::Vector3d normal;
  double t;
  Eigen::Vector3d n;
  std::uint32_t surface = 0;
  double reflectivity = 0;
  bool found = false;
  // Flat and ramp grounds are exact planes and cheap: cast them first so the grid walk stops
  // where the ray lands. Hills are marched, so only up to the nearest obstacle found.
  const bool ground_first = ground.type != Ground::Type::hills;
  if (ground_first && ground.cast(o, d, min_range, best, t, n))
    best = t, normal = n, surface = 0, reflectivity = ground.reflectivity, found = true;
  std::uint32_t index = 0;
  // Nothing below the lowest ground is visible to a ray from above it: a descending ray has
  // met the hills by the time it gets there, so the static cast (grid and brute force alike)
  // stops at that depth.
  double limit = best;
  if (!ground_first && d.z() < 0 && o.z() > ground.min_height())
    limit = std::min(limit, (ground.min_height() - o.z()) / d.z());
  if (brute ? cast_static_brute(o, d, min_range, limit, normal, index) : cast_static(o, d, min_range, limit, normal, index)) {
    best = limit, surface = prims[index].surface, reflectivity = prims[index].reflectivity, found = true;
  }
  if (!ground_first && ground.cast(o, d, min_range, best, t, n))
    best = t, normal = n, surface = 0, reflectivity = ground.reflectivity, found = true;
  if (cast_moving(o, d, t_s, min_range, best, normal, surface, reflectivity)) found = true;
  if (!found) return false;
  hit.range = best;
  hit.normal = normal;
  hit.surface = surface;
  hit.reflectivity = reflectivity;
  return true;
}

bool World::Impl::cast_moving(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_s, double min_range,
                              double& best, Eigen::Vector3d& normal, std::uint32_t& surface,
                              double& reflectivity) const noexcept {
  bool found = false;
  double t;
  Eigen::Vector3d n;
  for (const Person& p : people) {
    const Eigen::Vector2d c = p.position(t_s);
    // Cheap reject: the ray's closest horizontal approach to the walker's axis.
    const double h2 = d.x() * d.x() + d.y() * d.y();
    const double rx = c.x() - o.x(), ry = c.y() - o.y();
    if (h2 > 1e-18) {
      const double s = std::clamp((rx * d.x() + ry * d.y()) / h2, min_range, best);
      const double ex = o.x() + s * d.x() - c.x(), ey = o.y() + s * d.y() - c.y();
      if (ex * ex + ey * ey > p.radius * p.radius) continue;
    } else if (rx * rx + ry * ry > p.radius * p.radius) {
      continue;
    }
    const double z = ground.height(c.x(), c.y());
    const Primitive body = make_cylinder(c.x(), c.y(), p.radius, z, z + p.body_height, p.reflectivity);
    if (intersect(body, o, d, min_range, best, t, n))
      best = t, normal = n, surface = p.surface, reflectivity = p.reflectivity, found = true;
    const Primitive head = make_sphere({c.x(), c.y(), z + p.body_height + 0.6 * p.head_radius + 0.05}, p.head_radius, p.reflectivity);
    if (intersect(head, o, d, min_range, best, t, n))
      best = t, normal = n, surface = p.surface + 1, reflectivity = p.reflectivity, found = true;
  }
  for (const Timed& b : timed) {
    if (t_s < b.from_s || !(t_s < b.until_s)) continue;
    if (intersect(b.box, o, d, min_range, best, t, n))
      best = t, normal = n, surface = b.box.surface, reflectivity = b.box.reflectivity, found = true;
  }
  return found;
}

double World::Impl::clearance(double x, double y) const noexcept {
  const double z = ground.height(x, y);
  double best = std::numeric_limits<double>::infinity();
  for (const Primitive& p : prims) best = std::min(best, footprint_distance(p, x, y, z + kRobotBandLow, z + kRobotBandHigh));
  return best;
}

bool World::cast(const Ray& ray, double t_s, double min_range, double max_range, Hit& hit) const noexcept {
  return impl->cast(ray, t_s, min_range, max_range, hit, false);
}

bool World::cast_brute_force(const Ray& ray, double t_s, double min_range, double max_range, Hit& hit) const noexcept {
  return impl->cast(ray, t_s, min_range, max_range, hit, true);
}

double World::ground_height(double x, double y) const noexcept { return impl->ground.height(x, y); }
Eigen::Vector2d World::ground_gradient(double x, double y) const noexcept { return impl->ground.gradient(x, y); }
std::size_t World::surface_count() const noexcept {
  return 1 + impl->prims.size() + 2 * impl->people.size() + impl->timed.size();
}
std::size_t World::box_count() const noexcept { return impl->timed.size(); }

void World::add_box(const TimedBox& box) {
  auto copy = std::make_shared<Impl>(*impl);
  Primitive p = make_box(box.center, box.half_size, 0.0, box.reflectivity);
  p.surface = static_cast<std::uint32_t>(surface_count());
  copy->timed.push_back({p, box.from_s, box.until_s});
  impl = std::move(copy);
}
std::size_t World::people_count() const noexcept { return impl->people.size(); }
double World::clearance(double x, double y) const noexcept { return impl->clearance(x, y); }

}  // namespace tnr::sim
