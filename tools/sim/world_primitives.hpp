#pragma once
// The static surfaces of a world and their exact ray intersections. Every surface is a thin
// shell (a box seen from inside shows its far faces), and the normal returned faces the ray's
// origin: that is the side the lidar sees, which is what intensity and the tests need.
#include <Eigen/Core>
#include <cstdint>

namespace tnr::sim {

enum class PrimitiveKind : std::uint8_t { box, rect, cylinder, sphere };

struct Primitive {
  PrimitiveKind kind = PrimitiveKind::box;
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  // box: half extents along its (yawed) x, y and z; rect: half sizes along u and v;
  // cylinder: (radius, z_bottom, z_top) with center.xy the axis; sphere: (radius, -, -).
  Eigen::Vector3d size = Eigen::Vector3d::Zero();
  // box: (cos yaw, sin yaw); rect: u, v the in-plane unit axes, normal = u x v.
  double cos_yaw = 1, sin_yaw = 0;
  Eigen::Vector3d u = Eigen::Vector3d::UnitX(), v = Eigen::Vector3d::UnitY(), n = Eigen::Vector3d::UnitZ();
  double reflectivity = 0.5;
  std::uint32_t surface = 0;  // index in the world's surface list
};

// Constructors that validate nothing (the world builders do) but fill the derived fields.
Primitive make_box(const Eigen::Vector3d& center, const Eigen::Vector3d& half, double yaw, double reflectivity);
Primitive make_rect(const Eigen::Vector3d& center, const Eigen::Vector3d& u, const Eigen::Vector3d& v,
                    double half_u, double half_v, double reflectivity);
// A vertical wall rectangle from (x0, y0) to (x1, y1), z in [z0, z1].
Primitive make_wall(double x0, double y0, double x1, double y1, double z0, double z1, double reflectivity);
Primitive make_cylinder(double x, double y, double radius, double z0, double z1, double reflectivity);
Primitive make_sphere(const Eigen::Vector3d& center, double radius, double reflectivity);

// The nearest intersection with t in [t_min, t_max): on success sets t and normal (facing the
// origin) and returns true. `d` must be unit length.
bool intersect(const Primitive& p, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_min, double t_max,
               double& t, Eigen::Vector3d& normal) noexcept;

// The primitive's footprint in xy (an axis-aligned bounding rectangle) and z extent.
struct Bounds {
  double x0, y0, z0, x1, y1, z1;
};
Bounds bounds(const Primitive& p) noexcept;

// Horizontal distance from (x, y) to the primitive's footprint, counting only the part of the
// primitive with z in [z_lo, z_hi]; +inf when it has none there. Route clearance uses it.
double footprint_distance(const Primitive& p, double x, double y, double z_lo, double z_hi) noexcept;

}  // namespace tnr::sim
