#pragma once
// The envelope's figure, like seed 001's Figs. 5-7 (header-only: used by cmd_envelope.cpp
// alone): the route from above, at every node a bar across the path coloured by the quality
// predicted at each offset, its corridor's edges in black; beside it, when measured rows are
// given, the quality each repeat scan measured, drawn where it was.
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "tnr/png_image.hpp"
#include "tnr/prune_plot.hpp"

namespace tnr::tools::envelope_plot {

struct NodeBar {
  Eigen::Vector2d at;      // the node on the taught path (map frame)
  Eigen::Vector2d left;    // unit normal, positive offsets
  std::vector<double> offsets_m, quality;
  double left_m = 0, right_m = 0;  // the corridor
};

struct Measured {
  Eigen::Vector2d at;  // where the scan was: its node's place + offset along the normal
  double quality = 0;
};

// Below the success quality: dark red to orange; at or above: yellow to green.
inline Rgb quality_colour(double q, double success_quality) {
  const auto mix = [](Rgb a, Rgb b, double f) {
    f = std::clamp(f, 0.0, 1.0);
    const auto c = [f](std::uint8_t u, std::uint8_t v) { return static_cast<std::uint8_t>(std::lround(u + f * (v - u))); };
    return Rgb{c(a.r, b.r), c(a.g, b.g), c(a.b, b.b)};
  };
  if (!(q >= success_quality)) return mix({120, 0, 0}, {245, 150, 40}, q / std::max(success_quality, 1e-9));
  return mix({240, 220, 40}, {20, 150, 40}, (q - success_quality) / std::max(1.0 - success_quality, 1e-9));
}

inline PngImage plot(const std::vector<NodeBar>& bars, const std::vector<Measured>& measured, double success_quality,
                     const std::string& title) {
  const bool two = !measured.empty();
  const int panel = 800, H = 860, top = 80, margin = 40;
  const int W = two ? 2 * panel : panel;
  PngImage img(W, H);
  Eigen::Vector2d lo(std::numeric_limits<double>::max(), std::numeric_limits<double>::max()), hi = -lo;
  for (const auto& b : bars) lo = lo.cwiseMin(b.at), hi = hi.cwiseMax(b.at);
  if (bars.empty()) lo = hi = Eigen::Vector2d::Zero();
  lo.array() -= 1.5, hi.array() += 1.5;  // room for the bars
  const double s = std::min((panel - 2.0 * margin) / (hi.x() - lo.x()), (H - top - 2.0 * margin) / (hi.y() - lo.y()));
  const Eigen::Vector2d mid = (lo + hi) / 2;
  const auto px = [&](const Eigen::Vector2d& p, int x0) {
    return std::pair<int, int>{x0 + static_cast<int>(std::lround(panel / 2.0 + (p.x() - mid.x()) * s)),
                               static_cast<int>(std::lround(top + (H - top) / 2.0 - (p.y() - mid.y()) * s))};
  };
  const int dot = std::max(1, static_cast<int>(std::lround(0.06 * s)));
  for (const NodeBar& b : bars)
    for (std::size_t k = 0; k < b.offsets_m.size(); ++k) {
      const auto [x, y] = px(b.at + b.offsets_m[k] * b.left, 0);
      img.circle(x, y, dot, quality_colour(b.quality[k], success_quality));
    }
  for (const NodeBar& b : bars)
    for (const double edge : {b.left_m, -b.right_m}) {
      const auto [x, y] = px(b.at + edge * b.left, 0);
      img.circle(x, y, 1, prune_plot::kInk);
    }
  for (const Measured& m : measured) {
    const auto [x, y] = px(m.at, panel);
    img.circle(x, y, dot, quality_colour(m.quality, success_quality));
  }
  img.text(margin, 12, title, prune_plot::kInk, 2);
  img.text(margin, 40, "predicted quality (eq. 5) across the path at each node, black dots = corridor edges", prune_plot::kInk, 1);
  if (two) img.text(panel + margin, 40, "measured: the inlier ratio of each repeat scan, where it was", prune_plot::kInk, 1);
  // The colour scale: 0 .. success quality .. 1.
  for (int i = 0; i <= 200; ++i) img.fill_rect(margin + i, 56, margin + i, 66, quality_colour(i / 200.0, success_quality));
  img.text(margin, 70, "0", prune_plot::kInk, 1);
  img.text(margin + static_cast<int>(200 * success_quality) - 6, 70, prune_plot::fmt("%.2f", success_quality), prune_plot::kInk, 1);
  img.text(margin + 196, 70, "1", prune_plot::kInk, 1);
  const double bar_m = prune_plot::nice_length(150.0 / s);
  const int bar_px = static_cast<int>(std::lround(bar_m * s));
  img.fill_rect(margin, H - 30, margin + bar_px, H - 27, prune_plot::kInk);
  img.text(margin, H - 22, prune_plot::fmt("%g m", bar_m), prune_plot::kInk, 1);
  return img;
}

}  // namespace tnr::tools::envelope_plot
