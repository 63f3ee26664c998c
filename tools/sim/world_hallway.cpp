// hallway (seed 000): a straight corridor along +x with door bays on both walls. A closed door
// is a leaf set back in a shallow recess; an open one leads into a room (a few walls and some
// furniture), which gives the long, feature-poor corridor the few cues it has in reality.
#include <algorithm>
#include <utility>

#include "world_build.hpp"

namespace tnr::sim {

void build_hallway(config::Section& s, WorldBuilder& b) {
  const double L = s.real("length", std::nullopt, 15, 200), W = s.real("width", std::nullopt, 1.5, 10);
  const double H = s.real("height", std::nullopt, 2.2, 10);
  const Range wall_refl = read_range(s, "wall_reflectivity", 0, 1), door_refl = read_range(s, "door_reflectivity", 0, 1);
  const Range bay = read_range(s, "bay_width", 1.5, 20), gap = read_range(s, "bay_gap", 0, 20);
  const Range door_w = read_range(s, "door_width", 0.6, 3), door_h = read_range(s, "door_height", 1.8, 3);
  const Range recess = read_range(s, "recess_depth", 0.02, 1), room_depth = read_range(s, "room_depth", 1, 20);
  const double open_p = s.real("open_probability", std::nullopt, 0, 1);
  const Range features = read_range(s, "features_per_wall", 0, 50), feature_depth = read_range(s, "feature_depth", 0.02, 0.5);
  if (door_w.hi + 0.4 > bay.lo) s.error("bay_width", "expected min >= door_width max + 0.4");

  const double h = b.impl().ground.height(0, 0);
  b.add(make_rect({0.5 * L, 0, h + H}, Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(), 0.5 * L, 0.5 * W, b.uniform(wall_refl)));
  b.add(make_wall(0, -0.5 * W, 0, 0.5 * W, h, h + H, b.uniform(wall_refl)));
  b.add(make_wall(L, -0.5 * W, L, 0.5 * W, h, h + H, b.uniform(wall_refl)));
  for (const double side : {-1.0, 1.0}) {
    const double yw = side * 0.5 * W, refl = b.uniform(wall_refl);
    std::vector<std::pair<double, double>> openings;  // x spans of the doors: no features there
    double wall_from = 0, cursor = b.uniform(gap);
    for (;;) {
      const double bw = b.uniform(bay);
      if (cursor + bw > L - 0.3) break;
      const double dw = b.uniform(door_w), dh = b.uniform(door_h);
      const double dx0 = cursor + b.uniform(0.2, bw - dw - 0.2), dx1 = dx0 + dw;
      b.add(make_wall(wall_from, yw, dx0, yw, h, h + H, refl));
      b.add(make_wall(dx0, yw, dx1, yw, h + dh, h + H, refl));  // lintel
      openings.emplace_back(dx0, dx1);
      wall_from = dx1;
      if (b.chance(open_p)) {
        // A room behind the bay; the corridor wall is its front wall (two-sided rectangles).
        const double D = b.uniform(room_depth), yb = yw + side * D, rr = b.uniform(wall_refl);
        const double x0 = cursor, x1 = cursor + bw;
        b.add(make_wall(x0, yb, x1, yb, h, h + H, rr));
        b.add(make_wall(x0, yw, x0, yb, h, h + H, rr));
        b.add(make_wall(x1, yw, x1, yb, h, h + H, rr));
        b.add(make_rect({0.5 * (x0 + x1), 0.5 * (yw + yb), h + H}, Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(),
                        0.5 * bw, 0.5 * D, rr));
        // A desk or cabinet against the back wall, and the door leaf swung open against a jamb.
        const double fw = b.uniform(0.6, std::min(1.8, bw - 0.4)), fd = b.uniform(0.4, std::min(0.9, 0.5 * D));
        const double fh = b.uniform(0.7, 2.0), fx = b.uniform(x0 + 0.2 + 0.5 * fw, x1 - 0.2 - 0.5 * fw);
        b.add(make_box({fx, yb - side * (0.5 * fd + 0.02), h + 0.5 * fh}, {0.5 * fw, 0.5 * fd, 0.5 * fh}, 0, b.uniform(0.2, 0.8)));
        b.add(make_wall(dx0 - 0.02, yw + side * 0.02, dx0 - 0.02, yw + side * (dw + 0.02), h, h + dh, b.uniform(door_refl)));
      } else {
        const double r = b.uniform(recess), yr = yw + side * r;
        b.add(make_wall(dx0, yr, dx1, yr, h, h + dh, b.uniform(door_refl)));  // the leaf
        b.add(make_wall(dx0, yw, dx0, yr, h, h + dh, refl));                  // jambs
        b.add(make_wall(dx1, yw, dx1, yr, h, h + dh, refl));
        b.add(make_rect({0.5 * (dx0 + dx1), 0.5 * (yw + yr), h + dh}, Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(),
                        0.5 * dw, 0.5 * r, refl));
      }
      cursor += bw + b.uniform(gap);
    }
    b.add(make_wall(wall_from, yw, L, yw, h, h + H, refl));
    // Radiators, cabinets, notice boards: shallow boxes on the wall between the doors.
    const int n = b.integer(features);
    b.scatter(n, [&]() -> std::optional<Primitive> {
      const double fw = b.uniform(0.3, 1.5), fh = b.uniform(0.3, 1.2), fd = b.uniform(feature_depth);
      const double fx = b.uniform(0.3 + 0.5 * fw, L - 0.3 - 0.5 * fw);
      for (const auto& [a, c] : openings)
        if (fx + 0.5 * fw > a - 0.1 && fx - 0.5 * fw < c + 0.1) return std::nullopt;  // over a door
      const double z = h + b.uniform(0.1, 2.0 - fh) + 0.5 * fh;
      return make_box({fx, yw - side * 0.5 * fd, z}, {0.5 * fw, 0.5 * fd, 0.5 * fh}, 0, b.uniform(0.2, 0.9));
    });
  }
}

}  // namespace tnr::sim
