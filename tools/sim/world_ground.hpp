#pragma once
// The ground of a world: flat, a ramp (flat, then a constant slope along a heading, then a
// plateau), or gentle hills (a sum of a few plane waves). All analytic, so height and gradient
// are exact and the ray march can take the largest step the slope bound allows.
#include <Eigen/Core>
#include <array>

namespace tnr::sim {

struct Ground {
  enum class Type { flat, ramp, hills };
  Type type = Type::flat;
  double base = 0.0;  // height of the flat part / mean height of the hills
  double reflectivity = 0.3;
  // ramp: starts at `start` (along the heading from the origin), rises at `slope` (dz/ds)
  // for `length` metres, then stays level.
  double origin_x = 0, origin_y = 0, cos_h = 1, sin_h = 0, start = 0, slope = 0, length = 0;
  // hills: height = base + sum a_i sin(kx_i x + ky_i y + phase_i)
  struct Wave {
    double a = 0, kx = 0, ky = 0, phase = 0;
  };
  std::array<Wave, 4> waves{};

  double height(double x, double y) const noexcept;
  Eigen::Vector2d gradient(double x, double y) const noexcept;
  // Bounds used by the march: |gradient| <= lipschitz, height in [min_height, max_height].
  double lipschitz() const noexcept;
  double min_height() const noexcept;
  double max_height() const noexcept;

  // Caches the hills' bounds and active waves for the march; call after setting the fields
  // (World::load does). cast works without it, only slower.
  void prepare() noexcept;

  // Nearest crossing of the surface with t in [t_min, t_max). Flat and ramp: exact (planes);
  // hills: a march with steps the slope and curvature bounds make safe (at least 0.2 m: a
  // crossing shallower than that is millimetres deep on these smooth grounds), refined by
  // regula falsi once bracketed. The march evaluates the waves with an inline sincos that
  // agrees with std::sin/std::cos (height(), gradient()) to ~1e-15, and bounds each step by
  // the slope and curvature of the hills along this ray.
  bool cast(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_min, double t_max, double& t,
            Eigen::Vector3d& normal) const noexcept;

 private:
  struct March {
    int count = 0;  // waves with a != 0
    double lipschitz = 0, curvature = 0, lo = 0, hi = 0;
    std::array<Wave, 4> waves{};
  };
  March march_{};
  bool prepared_ = false;
  March make_march() const noexcept;
  bool cast_hills(const March& m, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_min, double t_max,
                  double& t, Eigen::Vector3d& normal) const noexcept;
  bool cast_ramp(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_min, double t_max, double& t,
                 Eigen::Vector3d& normal) const noexcept;
};

}  // namespace tnr::sim
