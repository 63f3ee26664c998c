// forest (seed 000): dense trees of varied trunk and canopy sizes, undergrowth and fallen
// logs, on gently rolling ground; the route follows a narrow path kept free of trunks
// (keep_clear each side). Unstructured and narrow: the hard case for ICP.
#include <cmath>
#include <numbers>

#include "world_build.hpp"

namespace tnr::sim {

void build_forest(config::Section& s, WorldBuilder& b) {
  const double x0 = s.real("x0", std::nullopt, -1e4, 1e4), x1 = s.real("x1", std::nullopt, -1e4, 1e4);
  const double y0 = s.real("y0", std::nullopt, -1e4, 1e4), y1 = s.real("y1", std::nullopt, -1e4, 1e4);
  if (x1 <= x0) s.error("x1", "expected x1 > x0");
  if (y1 <= y0) s.error("y1", "expected y1 > y0");
  const Range trees = read_range(s, "trees", 1, 20000), trunk_r = read_range(s, "trunk_radius", 0.02, 2);
  const double spacing = s.real("trunk_spacing", 1.0, 0, 20);
  const Range canopy_bottom = read_range(s, "canopy_bottom", 1.55, 30), canopy_r = read_range(s, "canopy_radius", 0.2, 10);
  const Range canopies = read_range(s, "canopies_per_tree", 0, 6);
  const Range bushes = read_range(s, "bushes", 0, 20000), bush_r = read_range(s, "bush_radius", 0.05, 2);
  const Range logs = read_range(s, "logs", 0, 2000), log_len = read_range(s, "log_length", 0.3, 20);
  const Ground& g = b.impl().ground;
  const auto x = [&] { return b.uniform(x0, x1); };
  const auto y = [&] { return b.uniform(y0, y1); };

  std::vector<Eigen::Vector3d> trunks;  // x, y, radius: keeps trunks apart
  const int n = b.integer(trees);
  for (int tries = 0; static_cast<int>(trunks.size()) < n && tries < 50 * n; ++tries) {
    const double tx = x(), ty = y(), r = b.uniform(trunk_r);
    bool crowded = false;
    for (const Eigen::Vector3d& t : trunks) crowded |= std::hypot(t.x() - tx, t.y() - ty) < spacing + r + t.z();
    if (crowded) continue;
    const double z = g.height(tx, ty), bottom = b.uniform(canopy_bottom);
    const int k = b.integer(canopies);
    double top = bottom + 1.0;
    std::vector<Primitive> crowns;
    for (int i = 0; i < k; ++i) {
      const double cr = b.uniform(canopy_r), off = b.uniform(0, 0.5 * cr), a = b.uniform(0, 2 * std::numbers::pi);
      const double cz = z + bottom + cr + b.uniform(0, 1.5);
      crowns.push_back(make_sphere({tx + off * std::cos(a), ty + off * std::sin(a), cz}, cr, b.uniform(0.1, 0.4)));
      top = std::max(top, cz - z);
    }
    if (!b.add(make_cylinder(tx, ty, r, z - 0.3, z + top, b.uniform(0.1, 0.35)))) continue;
    for (const Primitive& c : crowns) b.add(c);
    trunks.emplace_back(tx, ty, r);
  }
  b.scatter(b.integer(bushes), [&]() -> std::optional<Primitive> {
    const double bx = x(), by = y(), r = b.uniform(bush_r);
    if (b.chance(0.7)) return make_sphere({bx, by, g.height(bx, by) + 0.4 * r}, r, b.uniform(0.1, 0.4));
    const double hh = 0.5 * r;
    return make_box({bx, by, g.height(bx, by) + hh}, {r, 0.7 * r, hh}, b.uniform(0, std::numbers::pi), b.uniform(0.1, 0.4));
  });
  b.scatter(b.integer(logs), [&]() -> std::optional<Primitive> {
    const double lx = x(), ly = y(), r = b.uniform(0.1, 0.25);
    return make_box({lx, ly, g.height(lx, ly) + 0.7 * r}, {0.5 * b.uniform(log_len), r, r}, b.uniform(0, std::numbers::pi),
                    b.uniform(0.1, 0.3));
  });
}

}  // namespace tnr::sim
