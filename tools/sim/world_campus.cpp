// campus (seed 002, Section 6.1): a university campus on uneven ground, with buildings, trees,
// kerbs beside the paths, lamp posts, benches and hedges, and two nested loops that return to
// their start (the seed's inner 188 m and outer 284 m). Buildings are placed where the file
// says (the paths run between them); the rest is scattered, kept clear of both routes.
#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "world_build.hpp"

namespace tnr::sim {
namespace {

struct Kerb {
  Eigen::Vector2d centre, along;
  double half_length;
};

// A kerb in line with `k` and overlapping it (two routes' kerbs where their paths meet or run
// together): their faces would be coplanar, a tie no ray could settle.
bool overlaps(const Kerb& k, const Eigen::Vector2d& centre, const Eigen::Vector2d& along, double half_length) {
  const Eigen::Vector2d d = centre - k.centre;
  const double cross = k.along.x() * along.y() - k.along.y() * along.x();
  return std::abs(cross) < 1e-3 && std::abs(k.along.x() * d.y() - k.along.y() * d.x()) < 0.3 &&
         std::abs(d.dot(k.along)) < k.half_length + half_length + 0.05;
}

// Kerb pieces along the segment a -> c, `offset` to each side, leaving gaps (driveways,
// crossings). Pieces a route runs across are refused by the clearance check.
void add_kerbs(WorldBuilder& b, const Waypoint& a, const Waypoint& c, double offset, const Range& height, const Range& piece,
               const Range& gap, std::vector<Kerb>& placed) {
  const Eigen::Vector2d p0(a.x, a.y), p1(c.x, c.y);
  const double length = (p1 - p0).norm();
  if (length < 1.0) return;
  const Eigen::Vector2d along = (p1 - p0) / length, left(-along.y(), along.x());
  const double yaw = std::atan2(along.y(), along.x());
  const Ground& g = b.impl().ground;
  for (const double side : {-1.0, 1.0}) {
    for (double s0 = b.uniform(0, gap.hi); s0 < length;) {
      const double len = std::min(b.uniform(piece), length - s0);
      const Eigen::Vector2d m = p0 + along * (s0 + 0.5 * len) + left * (side * offset);
      const double hh = 0.5 * b.uniform(height);
      const bool free = std::none_of(placed.begin(), placed.end(), [&](const Kerb& k) { return overlaps(k, m, along, 0.5 * len); });
      if (len > 0.5 && free &&
          b.add(make_box({m.x(), m.y(), g.height(m.x(), m.y()) + hh}, {0.5 * len, 0.08, hh}, yaw, b.uniform(0.3, 0.5))))
        placed.push_back({m, along, 0.5 * len});
      s0 += len + b.uniform(gap);
    }
  }
}

}  // namespace

void build_campus(config::Section& s, WorldBuilder& b) {
  const double x0 = s.real("x0", std::nullopt, -1e4, 1e4), x1 = s.real("x1", std::nullopt, -1e4, 1e4);
  const double y0 = s.real("y0", std::nullopt, -1e4, 1e4), y1 = s.real("y1", std::nullopt, -1e4, 1e4);
  if (x1 <= x0) s.error("x1", "expected x1 > x0");
  if (y1 <= y0) s.error("y1", "expected y1 > y0");
  const Ground& g = b.impl().ground;
  for (config::Section& f : s.list("buildings")) {
    const double bx0 = f.real("x0", std::nullopt, -1e4, 1e4), bx1 = f.real("x1", std::nullopt, -1e4, 1e4);
    const double by0 = f.real("y0", std::nullopt, -1e4, 1e4), by1 = f.real("y1", std::nullopt, -1e4, 1e4);
    if (bx1 <= bx0 || by1 <= by0) f.error("x1", "expected x1 > x0 and y1 > y0");
    const double h = b.uniform(read_range(f, "height", 2, 100));
    f.finish();
    const double cx = 0.5 * (bx0 + bx1), cy = 0.5 * (by0 + by1), hx = 0.5 * (bx1 - bx0), hy = 0.5 * (by1 - by0);
    // Founded on the lowest corner of its footprint: on a slope a building stands in the ground.
    double z = g.height(cx, cy);
    for (const double dx : {-hx, hx})
      for (const double dy : {-hy, hy}) z = std::min(z, g.height(cx + dx, cy + dy));
    b.add(make_box({cx, cy, z - 0.5 + 0.5 * (h + 0.5)}, {hx, hy, 0.5 * (h + 0.5)}, 0, b.uniform(0.3, 0.6)));
    // Entrances and pilasters on the long faces give each facade its own signature.
    const bool long_x = hx >= hy;
    const double len = long_x ? hx : hy, depth = long_x ? hy : hx;
    for (const double side : {-1.0, 1.0})
      for (double t = -len + b.uniform(1, 3); t < len - 1; t += b.uniform(3, 8)) {
        const Eigen::Vector2d c = long_x ? Eigen::Vector2d(cx + t, cy + side * (depth + 0.3)) : Eigen::Vector2d(cx + side * (depth + 0.3), cy + t);
        const Eigen::Vector3d half = long_x ? Eigen::Vector3d(b.uniform(0.2, 0.8), 0.3, 0.5 * h) : Eigen::Vector3d(0.3, b.uniform(0.2, 0.8), 0.5 * h);
        b.add(make_box({c.x(), c.y(), z + 0.5 * h}, half, 0, b.uniform(0.2, 0.8)));
      }
  }
  const Range trees = read_range(s, "trees", 0, 5000), trunk_r = read_range(s, "trunk_radius", 0.05, 1.5);
  const Range crown_r = read_range(s, "crown_radius", 0.5, 8), crown_bottom = read_range(s, "crown_bottom", 1.6, 10);
  const Range posts = read_range(s, "lamp_posts", 0, 1000), benches = read_range(s, "benches", 0, 1000);
  const Range hedges = read_range(s, "hedges", 0, 1000), hedge_len = read_range(s, "hedge_length", 0.5, 50);
  const double kerb_offset = s.real("kerb_offset", 1.6, 0.5, 10);
  const Range kerb_h = read_range(s, "kerb_height", 0.02, 0.5), kerb_piece = read_range(s, "kerb_piece", 0.5, 100);
  const Range kerb_gap = read_range(s, "kerb_gap", 0, 100);
  const auto x = [&] { return b.uniform(x0, x1); };
  const auto y = [&] { return b.uniform(y0, y1); };
  const auto yaw = [&] { return b.uniform(0, std::numbers::pi); };
  b.scatter(b.integer(trees), [&]() -> std::optional<Primitive> {
    const double tx = x(), ty = y(), z = g.height(tx, ty), bottom = b.uniform(crown_bottom), cr = b.uniform(crown_r);
    const Primitive trunk = make_cylinder(tx, ty, b.uniform(trunk_r), z - 0.3, z + bottom + cr, b.uniform(0.1, 0.35));
    if (b.route_distance(trunk) < b.keep_clear()) return std::nullopt;
    b.add(make_sphere({tx, ty, z + bottom + cr}, cr, b.uniform(0.1, 0.4)));  // above the robot's band
    return trunk;
  });
  b.scatter(b.integer(posts), [&]() -> std::optional<Primitive> {
    const double px = x(), py = y(), z = g.height(px, py);
    return make_cylinder(px, py, b.uniform(0.06, 0.12), z, z + b.uniform(3.5, 6), b.uniform(0.5, 0.9));
  });
  b.scatter(b.integer(benches), [&]() -> std::optional<Primitive> {
    const double bx = x(), by = y();
    return make_box({bx, by, g.height(bx, by) + 0.225}, {b.uniform(0.7, 1.0), b.uniform(0.22, 0.3), 0.225}, yaw(), b.uniform(0.2, 0.6));
  });
  b.scatter(b.integer(hedges), [&]() -> std::optional<Primitive> {
    const double hx = x(), hy = y(), hh = b.uniform(0.3, 0.6);
    return make_box({hx, hy, g.height(hx, hy) + hh}, {0.5 * b.uniform(hedge_len), b.uniform(0.3, 0.5), hh}, yaw(), b.uniform(0.1, 0.3));
  });
  std::vector<Kerb> kerbs;
  for (const std::vector<Waypoint>& route : b.routes())
    for (std::size_t i = 0; i + 1 < route.size(); ++i)
      add_kerbs(b, route[i], route[i + 1], kerb_offset, kerb_h, kerb_piece, kerb_gap, kerbs);
}

}  // namespace tnr::sim
