// underpass (seed 002, Figs. 1-2 and 12-13): the path runs along +x under a bridge deck on
// pillars and abutments, then climbs a ramp (the ground's ramp: flat, then 8-10 degrees).
// Retaining walls line both sides. The deck is what a 2.5D elevation map must represent as
// two heights in one cell, and the ramp what it must not mistake for an obstacle.
#include <algorithm>
#include <cmath>

#include "world_build.hpp"

namespace tnr::sim {

void build_underpass(config::Section& s, WorldBuilder& b) {
  const double x_from = s.real("x_from", std::nullopt, -1e3, 1e3), x_to = s.real("x_to", std::nullopt, -1e3, 1e3);
  if (x_to <= x_from + 5) s.error("x_to", "expected x_to > x_from + 5");
  config::Section bridge = s.child("bridge");
  const double bx = b.uniform(read_range(bridge, "x", -1e3, 1e3)), bw = b.uniform(read_range(bridge, "deck_width", 2, 30));
  const double bz = b.uniform(read_range(bridge, "deck_bottom", 2.5, 20)), bt = b.uniform(read_range(bridge, "deck_thickness", 0.2, 3));
  const double span = b.uniform(read_range(bridge, "span", 6, 200));
  const Range pillar_r = read_range(bridge, "pillar_radius", 0.1, 3), pillar_y = read_range(bridge, "pillar_offset", 1, 50);
  const int pillars = b.integer(read_range(bridge, "pillars_per_side", 0, 10));
  bridge.finish();
  const Range wall_y = read_range(s, "wall_offset", 1, 50), wall_h = read_range(s, "wall_height", 0.3, 10);
  const Range seg = read_range(s, "wall_segment", 1, 100), seg_gap = read_range(s, "wall_gap", 0, 50);
  const Range posts = read_range(s, "posts", 0, 500), boxes = read_range(s, "boxes", 0, 500);
  const Ground& g = b.impl().ground;

  // Deck, parapets and abutments.
  const double ground_at_bridge = g.height(bx, 0);
  const double deck_z = ground_at_bridge + bz;
  b.add(make_box({bx, 0, deck_z + 0.5 * bt}, {0.5 * bw, 0.5 * span, 0.5 * bt}, 0, b.uniform(0.3, 0.6)));
  for (const double side : {-1.0, 1.0}) {
    b.add(make_box({bx + side * (0.5 * bw - 0.15), 0, deck_z + bt + 0.5}, {0.15, 0.5 * span, 0.5}, 0, b.uniform(0.3, 0.6)));
    const double ya = side * (0.5 * span - 1.5);
    b.add(make_box({bx, ya, ground_at_bridge + 0.5 * bz}, {0.5 * bw, 1.5, 0.5 * bz}, 0, b.uniform(0.3, 0.6)));
    const double py = side * b.uniform(pillar_y);
    for (int i = 0; i < pillars; ++i) {
      const double px = pillars == 1 ? bx : bx - 0.5 * bw + 0.6 + i * (bw - 1.2) / (pillars - 1);
      b.add(make_cylinder(px, py, b.uniform(pillar_r), ground_at_bridge - 0.2, deck_z, b.uniform(0.3, 0.6)));
    }
  }
  // Retaining walls in segments; each stands on the lowest ground under it and rises
  // wall_height above the highest, so it follows the ramp up.
  for (const double side : {-1.0, 1.0}) {
    const double yw = side * b.uniform(wall_y), wh = b.uniform(wall_h);
    for (double xa = x_from; xa < x_to;) {
      const double xb = std::min(x_to, xa + b.uniform(seg));
      const double lo = std::min(g.height(xa, yw), g.height(xb, yw)) - 0.3;
      const double hi = std::max(g.height(xa, yw), g.height(xb, yw)) + wh;
      b.add(make_box({0.5 * (xa + xb), yw + side * 0.15, 0.5 * (lo + hi)}, {0.5 * (xb - xa), 0.15, 0.5 * (hi - lo)}, 0,
                     b.uniform(0.3, 0.7)));
      xa = xb + b.uniform(seg_gap);
    }
  }
  const auto x = [&] { return b.uniform(x_from, x_to); };
  const auto y = [&] { return b.uniform(-wall_y.hi, wall_y.hi); };
  b.scatter(b.integer(posts), [&]() -> std::optional<Primitive> {
    const double px = x(), py = y(), z = g.height(px, py);
    return make_cylinder(px, py, b.uniform(0.04, 0.12), z - 0.2, z + b.uniform(0.8, 3), b.uniform(0.4, 0.9));
  });
  b.scatter(b.integer(boxes), [&]() -> std::optional<Primitive> {
    const double px = x(), py = y(), z = g.height(px, py), hh = b.uniform(0.2, 0.8);
    return make_box({px, py, z + hh - 0.2}, {b.uniform(0.2, 1.0), b.uniform(0.2, 0.8), hh}, b.uniform(0, 3.14159), b.uniform(0.2, 0.7));
  });
}

}  // namespace tnr::sim
