#pragma once
// What `tnr elevation` and `tnr map export` write of an elevation map: the CSV of its observed
// cells and the picture of their classes from above (legend and scale bar on the right), on
// which a command draws its own marks (the sensor's cross, the route) through pixel().
#include <Eigen/Core>
#include <ostream>
#include <string>
#include <utility>

#include "tnr/mapping/elevation_map.hpp"
#include "tnr/png_image.hpp"

namespace tnr::tools {

// Class colours in the spirit of seed 002 Figs 4-5: traversable green, vertical red, gap blue.
inline constexpr Rgb kClassColour[mapping::kPointClassCount] = {
    {190, 190, 190},  // unknown
    {60, 170, 75},    // traversable
    {230, 190, 40},   // above
    {215, 40, 40},    // vertical
    {40, 90, 220},    // gap
    {160, 60, 200},   // edge
};
inline constexpr Rgb kNotObservedColour{235, 235, 235};

// The CSV's header line (with its newline) and one row per observed cell, in the map's order.
inline constexpr const char* kCellsCsvHeader = "x,y,class,height,variance,lowest,mean,spread,min_z,max_z,count,intervals\n";
void write_cells_csv(const mapping::ElevationMap& map, std::ostream& out);

// The classes from above: one square of `cell_px` pixels per cell, or, for a grid wider than
// `max_side_px` (0: no limit), one pixel per block of `cells_per_px` cells, coloured by the
// block's most telling class (vertical, edge, gap, above, traversable, unknown).
// `fit_scale_bar`: the scale bar no longer than the legend panel is wide (`tnr elevation`
// keeps its own rule, a fifth of the map, for its pictures to stay as they were).
struct ElevationPicture {
  PngImage image{1, 1};
  int margin = 10;        // around the map square
  int side = 0;           // the map square's side in pixels
  int cell_px = 1;        // pixels per cell (1 when cells_per_px > 1)
  int cells_per_px = 1;   // cells per pixel (1 unless the grid is wider than the limit)
  int cells = 0;          // cells per side
  double resolution = 0;  // metres per cell
  Eigen::Vector2d lo = Eigen::Vector2d::Zero();  // the grid's lowest corner, map frame
  int legend_x = 0;       // the legend's left edge
  int legend_next_y = 0;  // below the last legend entry (a command may add its own)

  // The pixel of map-frame point `xy` (outside the square when the point is off the grid).
  std::pair<int, int> pixel(const Eigen::Vector2d& xy) const;
  bool inside_square(int x, int y) const { return x >= margin && y >= margin && x < margin + side && y < margin + side; }
};
ElevationPicture draw_elevation(const mapping::ElevationMap& map, int max_side_px = 0, bool fit_scale_bar = false);

}  // namespace tnr::tools
