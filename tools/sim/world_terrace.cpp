// terrace (seed 000's "terasse"): an open paved square with a building facade along one side,
// a few free-standing walls, benches, planters and lamp posts; people walk across it (added
// from the `people` section). Open space with sparse structure is what makes it hard.
#include <cmath>
#include <numbers>

#include "world_build.hpp"

namespace tnr::sim {

void build_terrace(config::Section& s, WorldBuilder& b) {
  const double sx = s.real("size_x", std::nullopt, 10, 500), sy = s.real("size_y", std::nullopt, 10, 500);
  const Range facade_h = read_range(s, "facade_height", 1, 50);
  const Range walls = read_range(s, "walls", 0, 50), wall_len = read_range(s, "wall_length", 0.5, 100);
  const Range wall_h = read_range(s, "wall_height", 0.3, 10);
  const Range benches = read_range(s, "benches", 0, 200), planters = read_range(s, "planters", 0, 200);
  const Range posts = read_range(s, "posts", 0, 200);
  const double h = b.impl().ground.height(0, 0);
  const auto x = [&] { return b.uniform(-0.5 * sx, 0.5 * sx); };
  const auto y = [&] { return b.uniform(-0.5 * sy, 0.5 * sy); };
  const auto yaw = [&] { return b.uniform(0, std::numbers::pi); };

  // The facade: a deep box along the +y edge with a few shallow window/door reveals in front.
  const double fh = b.uniform(facade_h), yf = 0.5 * sy;
  b.add(make_box({0, yf + 2.0, h + 0.5 * fh}, {0.5 * sx, 2.0, 0.5 * fh}, 0, b.uniform(0.3, 0.6)));
  for (double xc = -0.5 * sx + b.uniform(1, 4); xc < 0.5 * sx - 1; xc += b.uniform(3, 7))
    b.add(make_box({xc, yf - 0.1, h + 0.5 * fh}, {b.uniform(0.15, 0.4), 0.1, 0.5 * fh}, 0, b.uniform(0.3, 0.7)));  // pilasters

  b.scatter(b.integer(walls), [&]() -> std::optional<Primitive> {
    const double len = b.uniform(wall_len), wh = b.uniform(wall_h);
    return make_box({x(), y(), h + 0.5 * wh}, {0.5 * len, b.uniform(0.1, 0.2), 0.5 * wh}, yaw(), b.uniform(0.3, 0.7));
  });
  b.scatter(b.integer(benches), [&]() -> std::optional<Primitive> {
    return make_box({x(), y(), h + 0.225}, {b.uniform(0.7, 1.0), b.uniform(0.22, 0.3), 0.225}, yaw(), b.uniform(0.2, 0.6));
  });
  b.scatter(b.integer(planters), [&]() -> std::optional<Primitive> {
    const double ph = b.uniform(0.4, 1.0);
    if (b.chance(0.5)) return make_cylinder(x(), y(), b.uniform(0.3, 0.8), h, h + ph, b.uniform(0.2, 0.5));
    return make_box({x(), y(), h + 0.5 * ph}, {b.uniform(0.3, 1.0), b.uniform(0.3, 0.6), 0.5 * ph}, yaw(), b.uniform(0.2, 0.5));
  });
  b.scatter(b.integer(posts), [&]() -> std::optional<Primitive> {
    return make_cylinder(x(), y(), b.uniform(0.05, 0.1), h, h + b.uniform(3, 5), b.uniform(0.5, 0.9));
  });
}

}  // namespace tnr::sim
