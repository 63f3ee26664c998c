// loop: a closed route around a central building block, with distinctive structures around it
// (walls, posts, containers, a kiosk) so that the return to the start is recognisable.
#include <cmath>
#include <numbers>

#include "world_build.hpp"

namespace tnr::sim {

void build_loop(config::Section& s, WorldBuilder& b) {
  const Range block_x = read_range(s, "block_half_x", 1, 100), block_y = read_range(s, "block_half_y", 1, 100);
  const Range block_h = read_range(s, "block_height", 1, 50);
  const double ex = s.real("extent_x", std::nullopt, 5, 500), ey = s.real("extent_y", std::nullopt, 5, 500);
  const Range walls = read_range(s, "walls", 0, 100), wall_len = read_range(s, "wall_length", 0.5, 100);
  const Range posts = read_range(s, "posts", 0, 500), boxes = read_range(s, "boxes", 0, 500);
  const double h = b.impl().ground.height(0, 0);
  const double bhx = b.uniform(block_x), bhy = b.uniform(block_y), bh = b.uniform(block_h);
  b.add(make_box({0, 0, h + 0.5 * bh}, {bhx, bhy, 0.5 * bh}, 0, b.uniform(0.3, 0.6)));
  // Bays cut into the block's faces give each side its own signature.
  for (const double side : {-1.0, 1.0})
    for (double xc = -bhx + b.uniform(1, 3); xc < bhx - 1; xc += b.uniform(2.5, 6))
      b.add(make_box({xc, side * (bhy + 0.2), h + 0.5 * bh}, {b.uniform(0.2, 0.6), 0.2, 0.5 * bh}, 0, b.uniform(0.2, 0.8)));
  const auto x = [&] { return b.uniform(-ex, ex); };
  const auto y = [&] { return b.uniform(-ey, ey); };
  const auto yaw = [&] { return b.uniform(0, std::numbers::pi); };
  b.scatter(b.integer(walls), [&]() -> std::optional<Primitive> {
    const double wh = b.uniform(1, 3);
    return make_box({x(), y(), h + 0.5 * wh}, {0.5 * b.uniform(wall_len), b.uniform(0.1, 0.25), 0.5 * wh}, yaw(), b.uniform(0.3, 0.7));
  });
  b.scatter(b.integer(posts), [&]() -> std::optional<Primitive> {
    return make_cylinder(x(), y(), b.uniform(0.05, 0.2), h, h + b.uniform(1, 5), b.uniform(0.4, 0.9));
  });
  b.scatter(b.integer(boxes), [&]() -> std::optional<Primitive> {
    const double hh = b.uniform(0.3, 1.3);
    return make_box({x(), y(), h + hh}, {b.uniform(0.4, 3.0), b.uniform(0.4, 1.2), hh}, yaw(), b.uniform(0.2, 0.8));
  });
}

}  // namespace tnr::sim
