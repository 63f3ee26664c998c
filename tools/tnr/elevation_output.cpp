#include "tnr/elevation_output.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

namespace tnr::tools {

void write_cells_csv(const mapping::ElevationMap& map, std::ostream& out) {
  out << kCellsCsvHeader;
  char line[256];
  map.for_each_observed([&](const mapping::CellView& v) {
    std::snprintf(line, sizeof line, "%.3f,%.3f,%s,%.4f,%.6g,%.4f,%.4f,%.6g,%.4f,%.4f,%u,%u\n", v.centre.x(), v.centre.y(),
                  std::string(mapping::to_string(v.cls)).c_str(), v.height, v.variance, v.lowest, v.mean, v.height_spread,
                  v.min_z, v.max_z, v.count, static_cast<unsigned>(v.intervals));
    out << line;
  });
}

std::pair<int, int> ElevationPicture::pixel(const Eigen::Vector2d& xy) const {
  const double scale = static_cast<double>(cell_px) / (resolution * cells_per_px);  // pixels per metre
  const double x = margin + (xy.x() - lo.x()) * scale;
  const double y = margin + side - (xy.y() - lo.y()) * scale;  // map y up
  return {static_cast<int>(std::floor(x)), static_cast<int>(std::floor(y))};
}

namespace {

// Which class a block of cells drawn as one pixel shows: the one that matters most to a robot.
int class_rank(mapping::PointClass c) {
  switch (c) {
    case mapping::PointClass::Vertical: return 5;
    case mapping::PointClass::Edge: return 4;
    case mapping::PointClass::Gap: return 3;
    case mapping::PointClass::Above: return 2;
    case mapping::PointClass::Traversable: return 1;
    default: return 0;
  }
}

}  // namespace

ElevationPicture draw_elevation(const mapping::ElevationMap& map, int max_side_px, bool fit_scale_bar) {
  ElevationPicture p;
  const int n = map.cells_per_side();
  const double res = map.config().resolution_m;
  p.cells = n;
  p.resolution = res;
  p.cells_per_px = max_side_px > 0 && n > max_side_px ? (n + max_side_px - 1) / max_side_px : 1;
  const int k = p.cells_per_px;
  const int px = k > 1 ? 1 : std::max(1, 800 / n);
  p.cell_px = px;
  const int side = k > 1 ? (n + k - 1) / k : n * px, panel = 150, margin = 10;
  p.side = side;
  p.margin = margin;
  p.lo = map.centre() - Eigen::Vector2d::Constant(res * (n / 2) + res / 2);
  PngImage& img = p.image = PngImage(side + panel + 2 * margin, side + 2 * margin, {255, 255, 255});
  img.fill_rect(margin - 1, margin - 1, margin + side, margin + side, kNotObservedColour);
  std::vector<signed char> rank(k > 1 ? static_cast<std::size_t>(side) * static_cast<std::size_t>(side) : 0, -1);
  map.for_each_observed([&](const mapping::CellView& v) {
    const Eigen::Vector2d lo = map.centre() - Eigen::Vector2d::Constant(res * (n / 2) + res / 2);
    const int col = static_cast<int>(std::floor((v.centre.x() - lo.x()) / res));
    const int row = n - 1 - static_cast<int>(std::floor((v.centre.y() - lo.y()) / res));  // map y up
    const Rgb colour = kClassColour[mapping::index_of(v.cls)];
    if (k == 1) {
      img.fill_rect(margin + col * px, margin + row * px, margin + (col + 1) * px - 1, margin + (row + 1) * px - 1, colour);
      return;
    }
    const int x = std::clamp(col / k, 0, side - 1), y = std::clamp(row / k, 0, side - 1);
    signed char& r = rank[static_cast<std::size_t>(y) * static_cast<std::size_t>(side) + static_cast<std::size_t>(x)];
    const int mine = class_rank(v.cls);
    if (mine <= r) return;
    r = static_cast<signed char>(mine);
    img.set(margin + x, margin + y, colour);
  });
  // Legend.
  const int lx = margin + side + 12;
  p.legend_x = lx;
  img.text(lx, margin, "CLASSES", {0, 0, 0}, 1);
  for (std::size_t c = 1; c <= mapping::kPointClassCount; ++c) {
    const std::size_t cls = c % mapping::kPointClassCount;  // unknown last
    const int y = margin + 16 + static_cast<int>(c - 1) * 16;
    img.fill_rect(lx, y, lx + 10, y + 10, kClassColour[cls]);
    img.text(lx + 16, y + 2, std::string(mapping::kPointClassNames[cls]), {0, 0, 0}, 1);
  }
  img.fill_rect(lx, margin + 16 + 6 * 16, lx + 10, margin + 16 + 6 * 16 + 10, kNotObservedColour);
  img.text(lx + 16, margin + 16 + 6 * 16 + 2, "not observed", {0, 0, 0}, 1);
  p.legend_next_y = margin + 16 + 7 * 16;
  // Scale bar: a round length near a fifth of the map.
  const double size = n * res;
  double bar = 1;
  const auto bar_pixels = [&](double metres) {
    return static_cast<int>(k == 1 ? std::lround(metres / res * px) : std::lround(metres / res / k));
  };
  for (double step : {0.5, 1.0, 2.0, 5.0, 10.0, 20.0, 50.0, 100.0, 200.0, 500.0, 1000.0})
    if (step <= size / 5 && (!fit_scale_bar || step == 0.5 || bar_pixels(step) <= panel - 24)) bar = step;
  const int bar_px = bar_pixels(bar);
  const int by = margin + side - 20;
  img.fill_rect(lx, by, lx + bar_px, by + 3, {0, 0, 0});
  img.line(lx, by - 4, lx, by + 7, {0, 0, 0});
  img.line(lx + bar_px, by - 4, lx + bar_px, by + 7, {0, 0, 0});
  char label[32];
  std::snprintf(label, sizeof label, "%g m", bar);
  img.text(lx, by - 14, label, {0, 0, 0}, 1);
  return p;
}

}  // namespace tnr::tools
