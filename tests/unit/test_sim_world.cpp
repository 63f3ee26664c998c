// The simulator's worlds: exact primitive intersections, the grid against brute force, the
// five world files (load, determinism, route clearance), moving people, the ramp and hills.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <random>

#include "test_support.hpp"
#include "alloc_counter.hpp"
#include "tnr/config/config_file.hpp"
#include "world.hpp"
#include "world_impl.hpp"

namespace tnr::sim {
namespace {

using Eigen::Vector3d;
constexpr double kEps = 1e-9;
const char* const kWorlds[] = {"hallway", "terrace", "forest", "underpass", "loop", "campus"};

std::filesystem::path world_file(const std::string& name) {
  return std::filesystem::path(tnr::test::config_dir()) / "worlds" / (name + ".yaml");
}

struct Cast {
  bool hit = false;
  double t = 0;
  Vector3d n = Vector3d::Zero();
};
Cast cast(const Primitive& p, const Vector3d& o, const Vector3d& d, double t_min = 0, double t_max = 1e9) {
  Cast c;
  c.hit = intersect(p, o, d.normalized(), t_min, t_max, c.t, c.n);
  return c;
}

void expect_hit(const Cast& c, double t, const Vector3d& n) {
  ASSERT_TRUE(c.hit);
  EXPECT_NEAR(c.t, t, kEps);
  EXPECT_NEAR((c.n - n.normalized()).norm(), 0.0, 1e-9) << c.n.transpose();
}

// ---- primitives against closed forms ----

TEST(SimWorldPrimitive, BoxFacesInsideBehindAndGrazing) {
  const Primitive box = make_box({0, 0, 1}, {1, 0.5, 1}, 0, 0.5);
  expect_hit(cast(box, {-5, 0, 1}, {1, 0, 0}), 4.0, {-1, 0, 0});
  expect_hit(cast(box, {0, 3, 1}, {0, -1, 0}), 2.5, {0, 1, 0});
  expect_hit(cast(box, {0, 0, 5}, {0, 0, -1}), 3.0, {0, 0, 1});
  expect_hit(cast(box, {0.2, 0, 1}, {1, 0, 0}), 0.8, {-1, 0, 0});  // inside: the far face, facing us
  EXPECT_FALSE(cast(box, {5, 0, 1}, {1, 0, 0}).hit);               // behind
  EXPECT_TRUE(cast(box, {-5, 0.5 - 1e-9, 1}, {1, 0, 0}).hit);      // grazing, just inside
  EXPECT_FALSE(cast(box, {-5, 0.5 + 1e-9, 1}, {1, 0, 0}).hit);     // grazing, just outside
  EXPECT_FALSE(cast(box, {-5, 0, 1}, {1, 0, 0}, 0, 3.9).hit);      // beyond t_max
  expect_hit(cast(box, {-5, 0, 1}, {1, 0, 0}, 4.5), 6.0, {-1, 0, 0});  // t_min past the front face
  // Yawed 30 deg: along its own x axis the face is 1 m from the centre.
  const double yaw = std::numbers::pi / 6;
  const Primitive yawed = make_box({2, 3, 0}, {1, 0.5, 1}, yaw, 0.5);
  const Vector3d ax(std::cos(yaw), std::sin(yaw), 0);
  expect_hit(cast(yawed, Vector3d(2, 3, 0) - 5 * ax, ax), 4.0, -ax);
  const Vector3d ay(-std::sin(yaw), std::cos(yaw), 0);
  expect_hit(cast(yawed, Vector3d(2, 3, 0) + 4 * ay, -ay), 3.5, ay);
}

TEST(SimWorldPrimitive, RectHitsFromBothSidesAndIgnoresParallelRays) {
  const Primitive wall = make_wall(0, -1, 0, 1, 0, 2, 0.5);  // x = 0, y in [-1, 1], z in [0, 2]
  expect_hit(cast(wall, {-3, 0.5, 1}, {1, 0, 0}), 3.0, {-1, 0, 0});
  expect_hit(cast(wall, {3, 0.5, 1}, {-1, 0, 0}), 3.0, {1, 0, 0});
  expect_hit(cast(wall, {-3, 0, 1}, {3, 0.9, 0.5}), std::sqrt(9 + 0.81 + 0.25), {-1, 0, 0});
  EXPECT_FALSE(cast(wall, {-3, 1.1, 1}, {1, 0, 0}).hit);  // beside it
  EXPECT_FALSE(cast(wall, {-3, 0, 2.1}, {1, 0, 0}).hit);  // above it
  EXPECT_FALSE(cast(wall, {0, -5, 1}, {0, 1, 0}).hit);    // in its plane
  EXPECT_FALSE(cast(wall, {1, 0, 1}, {1, 0, 0}).hit);     // behind
  const Primitive ceiling = make_rect({0, 0, 3}, Vector3d::UnitX(), Vector3d::UnitY(), 2, 1, 0.5);
  expect_hit(cast(ceiling, {0.5, 0.5, 1}, {0, 0, 1}), 2.0, {0, 0, -1});
}

TEST(SimWorldPrimitive, CylinderSideCapsInsideAndTangent) {
  const Primitive c = make_cylinder(0, 0, 0.5, 0, 2, 0.5);
  expect_hit(cast(c, {-5, 0, 1}, {1, 0, 0}), 4.5, {-1, 0, 0});
  expect_hit(cast(c, {-5, 0.3, 1}, {1, 0, 0}), 4.6, {-0.8, 0.6, 0});
  expect_hit(cast(c, {0.1, 0, 5}, {0, 0, -1}), 3.0, {0, 0, 1});   // top cap
  expect_hit(cast(c, {0.1, 0, -2}, {0, 0, 1}), 2.0, {0, 0, -1});  // bottom cap
  expect_hit(cast(c, {0, 0, 1}, {1, 0, 0}), 0.5, {-1, 0, 0});     // inside: the far side
  expect_hit(cast(c, {0, 0, 1}, {0, 0, 1}), 1.0, {0, 0, -1});     // inside, up: the top cap
  EXPECT_FALSE(cast(c, {-5, 0, 2.1}, {1, 0, 0}).hit);  // over the top
  EXPECT_FALSE(cast(c, {5, 0, 1}, {1, 0, 0}).hit);     // behind
  EXPECT_TRUE(cast(c, {-5, 0.5 - 1e-7, 1}, {1, 0, 0}).hit);
  EXPECT_FALSE(cast(c, {-5, 0.5 + 1e-7, 1}, {1, 0, 0}).hit);
  // Oblique through the top rim: side at z > 2 is off the cylinder, so the cap is hit.
  const Vector3d d = Vector3d(1, 0, -1).normalized();
  expect_hit(cast(c, {-2.4, 0, 4}, d), std::sqrt(2.0) * 2.0, {0, 0, 1});
}

TEST(SimWorldPrimitive, SphereOutsideInsideBehindAndTangent) {
  const Primitive s = make_sphere({1, 2, 3}, 1.0, 0.5);
  expect_hit(cast(s, {-4, 2, 3}, {1, 0, 0}), 4.0, {-1, 0, 0});
  expect_hit(cast(s, {-4, 2.6, 3}, {1, 0, 0}), 4.2, {-0.8, 0.6, 0});
  expect_hit(cast(s, {1, 2, 3}, {0, 0, 1}), 1.0, {0, 0, -1});
  EXPECT_FALSE(cast(s, {3, 2, 3}, {1, 0, 0}).hit);
  EXPECT_FALSE(cast(s, {-4, 3 + 1e-7, 3}, {1, 0, 0}).hit);
  EXPECT_TRUE(cast(s, {-4, 3 - 1e-7, 3}, {1, 0, 0}).hit);
}

TEST(SimWorldPrimitive, FootprintDistance) {
  EXPECT_NEAR(footprint_distance(make_cylinder(0, 0, 0.5, 0, 2, 0.5), 3, 4, 0, 1), 4.5, kEps);
  EXPECT_TRUE(std::isinf(footprint_distance(make_cylinder(0, 0, 0.5, 2, 3, 0.5), 3, 4, 0, 1.5)));
  EXPECT_NEAR(footprint_distance(make_wall(0, -1, 0, 1, 0, 2, 0.5), 2, 3, 0, 1), std::hypot(2.0, 2.0), kEps);
  EXPECT_NEAR(footprint_distance(make_box({0, 0, 0.5}, {1, 1, 0.5}, std::numbers::pi / 4, 0.5), 3, 0, 0, 1),
              3 - std::sqrt(2.0), kEps);
}

// ---- ground ----

TEST(SimWorldGround, RampSlopeHeightGradientAndCasts) {
  const World w = World::load(world_file("underpass"), 7, 1);
  const Ground& g = w.impl->ground;
  const double slope = std::atan(g.slope) * 180 / std::numbers::pi;
  EXPECT_GE(slope, 8.0);
  EXPECT_LE(slope, 10.0);
  EXPECT_DOUBLE_EQ(w.ground_height(10, 3), 0.0);
  EXPECT_NEAR(w.ground_height(30, -2), 5 * g.slope, 1e-12);
  EXPECT_NEAR(w.ground_height(60, 0), 15 * g.slope, 1e-12);
  EXPECT_NEAR(w.ground_gradient(30, 1).x(), g.slope, 1e-12);
  EXPECT_NEAR(w.ground_gradient(30, 1).y(), 0.0, 1e-12);
  EXPECT_NEAR(w.ground_gradient(10, 1).norm(), 0.0, 1e-12);
  // A slanted ray onto the slope against the plane z = s (x - 25).
  const Vector3d o(20, 0, 1.0), d = Vector3d(1, 0.05, -0.08).normalized();
  const double s = g.slope, t = (s * (o.x() - 25) - o.z()) / (d.z() - s * d.x());
  double th;
  Vector3d n;
  ASSERT_TRUE(g.cast(o, d, 0.3, 100, th, n));
  EXPECT_NEAR(th, t, 1e-6);
  EXPECT_NEAR((n - Vector3d(-s, 0, 1).normalized()).norm(), 0.0, 1e-9);
}

TEST(SimWorldGround, HillsCastDownMatchesHeightAndGradientMatchesDifferences) {
  const World w = World::load(world_file("forest"), 3, 1);
  const Ground& g = w.impl->ground;
  ASSERT_EQ(g.type, Ground::Type::hills);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-10, 60);
  for (int i = 0; i < 200; ++i) {
    const double x = u(rng), y = u(rng) * 0.4, h = g.height(x, y);
    double t;
    Vector3d n;
    ASSERT_TRUE(g.cast({x, y, h + 2}, {0, 0, -1}, 0.3, 100, t, n));
    EXPECT_NEAR(t, 2.0, 1e-4);  // the march converges to 10 um
    const double e = 1e-5;
    const Eigen::Vector2d fd((g.height(x + e, y) - g.height(x - e, y)) / (2 * e),
                             (g.height(x, y + e) - g.height(x, y - e)) / (2 * e));
    EXPECT_NEAR((g.gradient(x, y) - fd).norm(), 0.0, 1e-6);
    // Oblique rays land on the surface.
    const Vector3d o(x, y, h + 1.0), d = Vector3d(std::cos(i), std::sin(i), -0.2).normalized();
    if (g.cast(o, d, 0.3, 100, t, n)) {
      const Vector3d p = o + t * d;
      EXPECT_NEAR(p.z(), g.height(p.x(), p.y()), 1e-4);
    }
  }
}

// ---- worlds ----

// Rays like a lidar's, from points along the route (plus some in any direction).
std::vector<Ray> route_rays(const World& w, int count, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  const auto& r = w.route();
  std::vector<Ray> rays;
  for (int i = 0; i < count; ++i) {
    const std::size_t k = static_cast<std::size_t>(u(rng) * (r.size() - 1));
    const double f = u(rng);
    const double x = r[k].x + f * (r[k + 1].x - r[k].x) + (u(rng) - 0.5);
    const double y = r[k].y + f * (r[k + 1].y - r[k].y) + (u(rng) - 0.5);
    const double z = w.ground_height(x, y) + 0.3 + 1.7 * u(rng);
    const double az = 2 * std::numbers::pi * u(rng);
    const double el = i % 4 == 0 ? std::asin(2 * u(rng) - 1) : (-31 + 42 * u(rng)) * std::numbers::pi / 180;
    rays.push_back({{x, y, z}, {std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el)}});
  }
  return rays;
}

class SimWorldFile : public ::testing::TestWithParam<const char*> {};

TEST_P(SimWorldFile, LoadsAndItsRouteIsClear) {
  const World w = World::load(world_file(GetParam()), 1, 1);
  EXPECT_EQ(w.name(), GetParam());
  ASSERT_GE(w.route().size(), 2u);
  double length = 0, worst = 1e9;
  for (std::size_t i = 0; i + 1 < w.route().size(); ++i) {
    const Eigen::Vector2d a(w.route()[i].x, w.route()[i].y), b(w.route()[i + 1].x, w.route()[i + 1].y);
    length += (b - a).norm();
    for (double f = 0; f <= 1.0; f += 0.1 / std::max((b - a).norm(), 0.1)) {
      const Eigen::Vector2d p = a + f * (b - a);
      worst = std::min(worst, w.clearance(p.x(), p.y()));
    }
  }
  EXPECT_GE(worst, 0.8) << GetParam();
  EXPECT_GE(length, 15.0);
  std::printf("[ world    ] %-9s %5zu surfaces, %zu people, route %.1f m, clearance >= %.2f m, cell %.2f m, %zu global\n",
              GetParam(), w.surface_count(), w.people_count(), length, worst, w.impl->grid.cell,
              w.impl->grid.global.size());
}

TEST_P(SimWorldFile, GridAgreesWithBruteForce) {
  const World w = World::load(world_file(GetParam()), 2, 3);
  const std::vector<Ray> rays = route_rays(w, 20000, 11);
  int hits = 0;
  for (std::size_t i = 0; i < rays.size(); ++i) {
    const double t = 1.7e9 + 0.001 * static_cast<double>(i);
    Hit a, b;
    const bool ha = w.cast(rays[i], t, 0.3, 100, a), hb = w.cast_brute_force(rays[i], t, 0.3, 100, b);
    ASSERT_EQ(ha, hb) << "ray " << i;
    if (!ha) continue;
    ++hits;
    ASSERT_NEAR(a.range, b.range, 1e-9) << "ray " << i;
    if (a.range != b.range) continue;  // a tie between two surfaces may resolve either way
    EXPECT_EQ(a.surface, b.surface) << "ray " << i;
    EXPECT_NEAR((a.normal - b.normal).norm(), 0.0, 1e-12);
    EXPECT_LE(a.normal.dot(rays[i].direction), 1e-12);  // facing the sensor
  }
  EXPECT_GT(hits, 10000);
}

TEST_P(SimWorldFile, SameSeedSameWorldOtherSeedOtherWorld) {
  const World a = World::load(world_file(GetParam()), 42, 1), b = World::load(world_file(GetParam()), 42, 1);
  const World c = World::load(world_file(GetParam()), 43, 1);
  const std::vector<Ray> rays = route_rays(a, 2000, 5);
  int differ = 0;
  for (const Ray& r : rays) {
    Hit ha, hb, hc;
    const bool ba = a.cast(r, 0, 0.3, 100, ha), bb = b.cast(r, 0, 0.3, 100, hb), bc = c.cast(r, 0, 0.3, 100, hc);
    ASSERT_EQ(ba, bb);
    if (ba) {
      ASSERT_EQ(ha.range, hb.range);
      ASSERT_EQ(ha.surface, hb.surface);
    }
    differ += ba != bc || (ba && std::abs(ha.range - hc.range) > 1e-6);
  }
  EXPECT_GT(differ, 50) << "seed 43 should be another world";
}

TEST_P(SimWorldFile, CastDoesNotAllocate) {
  const World w = World::load(world_file(GetParam()), 1, 1);
  const std::vector<Ray> rays = route_rays(w, 2000, 9);
  test::AllocationCounter counter;
  int hits = 0;
  Hit h;
  for (const Ray& r : rays) hits += w.cast(r, 1.7e9, 0.3, 100, h);
  EXPECT_EQ(counter.count(), 0u);
  EXPECT_GT(hits, 0);
}

TEST_P(SimWorldFile, PrintsCastsPerSecond) {
  const World w = World::load(world_file(GetParam()), 1, 1);
  const std::vector<Ray> rays = route_rays(w, 200000, 13);
  Hit h;
  int hits = 0;
  const auto t0 = std::chrono::steady_clock::now();
  for (const Ray& r : rays) hits += w.cast(r, 1.7e9, 0.3, 100, h);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("[ casts/s  ] %-9s %.2f M/s (%d%% hit; timing is not asserted: see bench_sim_world)\n", GetParam(),
              static_cast<double>(rays.size()) / s / 1e6, 100 * hits / static_cast<int>(rays.size()));
}

INSTANTIATE_TEST_SUITE_P(Worlds, SimWorldFile, ::testing::ValuesIn(kWorlds));

// Seed 002's campus: two named loops of the seed's lengths, each back at its start, both clear
// of every obstacle (the kerbs, trees and buildings were placed clear of both), and the same
// static world whichever route is asked for.
TEST(SimCampus, HasAnInnerLoopOf188AndAnOuterOf284MetresBothClearAndBackAtTheirStart) {
  const World inner = World::load(world_file("campus"), 1, 1, "inner"), outer = World::load(world_file("campus"), 1, 1, "outer");
  EXPECT_EQ(inner.route_names(), (std::vector<std::string>{"inner", "outer"}));
  for (const auto& [w, seed_length] : {std::pair{&inner, 188.0}, std::pair{&outer, 284.0}}) {
    const auto& r = w->route();
    double length = 0, worst = 1e9;
    for (std::size_t i = 0; i + 1 < r.size(); ++i) {
      const Eigen::Vector2d a(r[i].x, r[i].y), b(r[i + 1].x, r[i + 1].y);
      length += (b - a).norm();
      for (double f = 0; f <= 1.0; f += 0.1 / (b - a).norm()) worst = std::min(worst, w->clearance(a.x() + f * (b - a).x(), a.y() + f * (b - a).y()));
    }
    EXPECT_NEAR(length, seed_length, 0.5) << w->route_name();
    EXPECT_EQ(r.front().x, r.back().x);
    EXPECT_EQ(r.front().y, r.back().y);
    EXPECT_GE(worst, 1.2) << w->route_name();  // keep_clear: the kerbs stand 1.6 m off the centre line
  }
  EXPECT_GT(inner.motion().slip, 0.0);  // outdoors: the wheels slip
  const std::vector<Ray> rays = route_rays(inner, 2000, 3);
  for (const Ray& ray : rays) {
    Hit a, b;
    ASSERT_EQ(inner.cast(ray, 0, 0.3, 100, a), outer.cast(ray, 0, 0.3, 100, b));
    EXPECT_EQ(a.range, b.range);
  }
}

TEST(SimCampus, AnUnknownRouteOrARouteOfAOneRouteWorldIsRefusedNamingTheRoutes) {
  try {
    World::load(world_file("campus"), 1, 1, "middle");
    ADD_FAILURE() << "loaded";
  } catch (const config::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("no route named \"middle\" (this world's: inner, outer)"), std::string::npos) << e.what();
  }
  EXPECT_THROW(World::load(world_file("loop"), 1, 1, "inner"), config::ConfigError);
}

TEST(SimWorld, HallwayWallsAndUnderpassDeck) {
  const World h = World::load(world_file("hallway"), 1, 1);
  Hit hit;
  ASSERT_TRUE(h.cast({{h.route()[0].x, 0, 1.0}, {0, 0, 1}}, 0, 0.3, 100, hit));
  EXPECT_NEAR(hit.range, 1.7, 1e-9);  // the ceiling at 2.7 m
  ASSERT_TRUE(h.cast({{h.route()[0].x, 0, 0.8}, {0, 0, -1}}, 0, 0.3, 100, hit));
  EXPECT_NEAR(hit.range, 0.8, 1e-9);
  EXPECT_EQ(hit.surface, 0u);
  const World u = World::load(world_file("underpass"), 1, 1);
  const Primitive& deck = u.impl->prims.front();
  ASSERT_TRUE(u.cast({{deck.center.x(), 0, 0.8}, {0, 0, 1}}, 0, 0.3, 100, hit));
  EXPECT_NEAR(hit.range, deck.center.z() - deck.size.z() - 0.8, 1e-9);
  EXPECT_GE(hit.range + 0.8, 4.0);
}

TEST(SimWorld, LoopReturnsToItsStart) {
  const World w = World::load(world_file("loop"), 1, 1);
  const auto& r = w.route();
  EXPECT_EQ(r.front().x, r.back().x);
  EXPECT_EQ(r.front().y, r.back().y);
  double length = 0;
  for (std::size_t i = 0; i + 1 < r.size(); ++i) length += std::hypot(r[i + 1].x - r[i].x, r[i + 1].y - r[i].y);
  EXPECT_GE(length, 60.0);
  EXPECT_LE(length, 100.0);
}

TEST(SimWorld, PeopleWalkAndTheRaysSeeThemMove) {
  const World w = World::load(world_file("terrace"), 1, 4);
  ASSERT_GE(w.people_count(), 3u);
  ASSERT_LE(w.people_count(), 6u);
  int checked = 0;
  for (const Person& p : w.impl->people) {
    EXPECT_GE(p.speed, 1.0);
    EXPECT_LE(p.speed, 1.4);
    double t0 = 1.7e9;
    while ((p.position(t0 + 2) - p.position(t0)).norm() < 1.5) t0 += 0.37;  // not at a turn
    const Eigen::Vector2d c = p.position(t0);
    for (int k = 0; k < 8; ++k) {
      const Eigen::Vector2d dir(std::cos(k * std::numbers::pi / 4), std::sin(k * std::numbers::pi / 4));
      const Eigen::Vector2d from = c - 2.0 * dir;
      const Ray ray{{from.x(), from.y(), w.ground_height(c.x(), c.y()) + 1.0}, {dir.x(), dir.y(), 0}};
      Hit a, b;
      if (!w.cast(ray, t0, 0.3, 100, a) || a.surface != p.surface) continue;  // something in between
      EXPECT_NEAR(a.range, 2.0 - p.radius, 1e-9);
      const bool hb = w.cast(ray, t0 + 2, 0.3, 100, b);
      EXPECT_TRUE(!hb || b.surface != p.surface || std::abs(b.range - a.range) > 0.05);
      ++checked;
      break;
    }
  }
  EXPECT_GE(checked, 2);
  // Another motion seed walks them elsewhere; the static world stays.
  const World other = World::load(world_file("terrace"), 1, 5);
  EXPECT_EQ(other.impl->prims.size(), w.impl->prims.size());
  EXPECT_NE(other.impl->people[0].position(0), w.impl->people[0].position(0));
}

// ---- bad files ----

std::filesystem::path write_temp(const std::string& name, const std::string& text) {
  const auto path = std::filesystem::temp_directory_path() / name;
  std::ofstream(path) << text;
  return path;
}

std::string with_replaced(const std::string& text, const std::string& from, const std::string& to) {
  std::string s = text;
  const auto at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) s.replace(at, from.size(), to);
  return s;
}

TEST(SimWorld, BadFilesAreRefusedNamingFileAndKey) {
  std::ifstream in(world_file("forest"));
  const std::string good((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const struct {
    std::string from, to, key;
  } cases[] = {
      {"trunk_spacing", "trunk_spaceing", "forest.trunk_spaceing"},                         // typo
      {"trunk_radius: {min: 0.1, max: 0.5}", "trunk_radius: {min: 0.6, max: 0.5}", "forest.trunk_radius.max"},
      {"kind: forest", "kind: jungle", "kind"},
      {"type: hills", "type: mountains", "ground.type"},
      {"{x: 8.0, y: 2.5}", "{x: 8.0}", "route[1].y"},
  };
  for (const auto& c : cases) {
    const auto path = write_temp("tnr_bad_world.yaml", with_replaced(good, c.from, c.to));
    try {
      (void)World::load(path, 1, 1);
      ADD_FAILURE() << "accepted " << c.to;
    } catch (const config::ConfigError& e) {
      EXPECT_EQ(e.file(), path.string()) << e.what();
      EXPECT_EQ(e.key(), c.key) << e.what();
    }
    std::filesystem::remove(path);
  }
  EXPECT_THROW((void)World::load("no_such_world", 1, 1), config::ConfigError);
}

}  // namespace
}  // namespace tnr::sim
