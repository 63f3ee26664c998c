#pragma once
// The extended elevation map of seed 002 (Pfaff, Triebel & Burgard), Section 3, with the cell
// classes of Section 4, in fixed memory around the robot.
//
// A square grid of cells centred near the robot. It moves with the robot as a circular buffer
// (as grid_map does): move_to() changes which cells the storage indices stand for and clears
// only the cells that left; nothing is copied. Each cell keeps
//   - the Kalman-fused height and its variance, eq. (1)-(2), with a sensor model whose height
//     variance grows linearly with the beam's range (seed 002, Fig. 3);
//   - the count, mean and spread of all heights that fell into it (the "variance of the height
//     of all measurements" that marks cells not seen from above);
//   - a bounded set of height intervals, joined when closer than `interval_join_m` (10 cm), to
//     find gaps higher than the robot and the lowest traversable elevation below them;
//   - its class (point_class.hpp), recomputed as data comes in.
// All storage is allocated by the constructor; insert(), move_to(), classify() and the feature
// extraction never allocate (a test counts allocations).
#include <Eigen/Geometry>
#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>

#include "tnr/firmware_iface/scan.hpp"
#include "tnr/mapping/feature_cloud.hpp"
#include "tnr/mapping/point_class.hpp"

namespace tnr::mapping {

struct ElevationMapConfig {
  double resolution_m = 0.10;  // cell side (seed 002: 10 x 10 cm)
  double size_m = 40.0;        // side of the square grid, centred on the robot
  // Sensor model (seed 002, Fig. 3): height variance of one return = base + per_m * range.
  double variance_base_m2 = 0.0004;
  double variance_per_m_m2 = 0.0001;
  double min_range_m = 1.0;    // returns nearer than this are ignored (the robot itself)
  double max_range_m = 100.0;
  // Classes (seed 002, Sections 3-4).
  double vertical_variance_m2 = 0.01;      // spread of heights over this: not seen from above
  double interval_join_m = 0.10;           // intervals closer than this are one (10 cm)
  double robot_height_m = 0.8;             // a gap taller than this is passable below
  double traversable_normal_deg = 83.0;    // normal elevation above this: traversable
  double edge_height_m = 0.20;             // more than this above the neighbours: edge
  int plane_fit_radius_cells = 1;          // neighbourhood of the plane fit: (2r+1)^2 cells
  int min_points_per_cell = 2;             // fewer: the cell stays unknown
  int max_intervals = 4;                   // per cell, 2..16; when full, the closest pair is merged
  // Feature extraction for ICP (seed 002, Sec. 4: about 1,000 cells per class, random).
  int features_per_class = 1000;
  // Most cells one scan may touch (sizes the touched-cell list; the rest are counted).
  std::size_t max_touched_cells = 200000;
};

// The farthest a sensor may be from the map frame's origin, m (an Earth-centred frame is within
// 6.4e6 m; UTM eastings and northings within 1e7 m). A pose beyond it puts every point outside.
inline constexpr double kMaxCoordinateM = 1e8;

// Where a scan's points went.
struct InsertStats {
  std::size_t inserted = 0;       // fused into a cell
  std::size_t out_of_range = 0;   // range outside [min_range_m, max_range_m]
  std::size_t outside_grid = 0;   // beyond the grid's extent
  std::size_t invalid = 0;        // not finite, or exactly (0,0,0)
  std::size_t touched_cells = 0;  // distinct cells updated
  std::size_t touched_overflow = 0;  // updates beyond max_touched_cells (classified late)
};

// A read-only look at one cell (copied out; the map keeps its own layout).
struct CellView {
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();  // map frame, metres
  PointClass cls = PointClass::Unknown;
  float height = 0;          // Kalman-fused height, eq. (1)
  float variance = 0;        // its variance, eq. (2)
  float lowest = 0;          // lowest traversable elevation (the top of the lowest interval)
  float min_z = 0, max_z = 0;
  float height_spread = 0;   // variance of all measured heights in the cell
  float mean = 0;            // their plain mean (what a classic, single-height map would keep)
  std::uint32_t count = 0;   // measurements fused
  std::uint8_t intervals = 0;
  Eigen::Vector3f feature = Eigen::Vector3f::Zero();  // the point ICP uses for this cell
};

class ElevationMap {
 public:
  // Allocates all storage. The config must be valid (elevation_settings validates files);
  // out-of-range values are clamped to what the storage can represent.
  explicit ElevationMap(const ElevationMapConfig& config);
  ~ElevationMap();
  ElevationMap(ElevationMap&&) noexcept;
  ElevationMap& operator=(ElevationMap&&) noexcept;

  const ElevationMapConfig& config() const noexcept;
  int cells_per_side() const noexcept;
  Eigen::Vector2d centre() const noexcept;  // the map-frame point the grid is centred on

  // Recentres the grid on `xy` (snapped to the cell lattice). Cells that leave the grid are
  // cleared; the rest keep their data in place.
  void move_to(const Eigen::Vector2d& xy) noexcept;
  // Forgets every cell (keeps the storage).
  void clear() noexcept;

  // Fuses a scan: points in the sensor frame, `T_map_sensor` the sensor's 6-DoF pose (roll and
  // pitch matter on slopes). Touched cells are remembered for classify().
  InsertStats insert(const fw::Scan& scan, const Eigen::Isometry3d& T_map_sensor) noexcept;
  InsertStats insert(std::span<const Eigen::Vector3f> points_sensor,
                     const Eigen::Isometry3d& T_map_sensor) noexcept;

  // Reclassifies the cells touched since the last call and their neighbours (a cell's class
  // depends on its neighbourhood: plane fit, edge test).
  void classify() noexcept;

  // The cell holding map-frame point `xy`, if inside the grid and observed.
  std::optional<CellView> cell_at(const Eigen::Vector2d& xy) const noexcept;
  // Visits every observed cell in row-major order of map-frame coordinates (rows of
  // increasing y, each of increasing x).
  template <class Visitor>
  void for_each_observed(Visitor&& visit) const {
    const int n = cells_per_side();
    CellView view;
    for (int row = 0; row < n; ++row)
      for (int col = 0; col < n; ++col)
        if (observed_at(col, row, view)) visit(static_cast<const CellView&>(view));
  }
  // The cell at column `col` (x), row `row` (y) of the window, counted from its lowest corner
  // (0..cells_per_side()-1): true and `out` filled when observed.
  bool observed_at(int col, int row, CellView& out) const noexcept;
  std::size_t observed_cells() const noexcept;
  // Observed cells of each class (index_of(PointClass)), counted over the whole grid.
  std::array<std::size_t, kPointClassCount> class_counts() const noexcept;

  // Up to config().features_per_class feature points per class (not Unknown), chosen at random
  // but deterministically for a given `seed`, in the map frame. Returns the number written.
  // The point of a cell: (centre, fused height) for traversable, above and edge cells; the
  // lowest point for vertical cells (seed 002's d_v); the underside of the overhang for gap
  // cells. Uses scratch storage of the map: not to be called concurrently on one map.
  std::size_t extract_features(FeatureCloud& out, std::uint64_t seed) const noexcept;
  // Tags each point (in the sensor frame, pose T_map_sensor) with the class of its cell and the
  // cell's height variance, writing the point unchanged (sensor frame) into `out`. Points
  // outside the grid or in unobserved cells are tagged Unknown. Returns the number written.
  std::size_t label_points(std::span<const Eigen::Vector3f> points_sensor,
                           const Eigen::Isometry3d& T_map_sensor, FeatureCloud& out) const noexcept;

  // Bytes of storage held (fixed at construction).
  std::size_t footprint_bytes() const noexcept;

  // Implementation detail (mapping/src/elevation_map_impl.hpp).
  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace tnr::mapping
