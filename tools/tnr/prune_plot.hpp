#pragma once
// The pruner's figures, drawn with PngImage (header-only: used by cmd_prune.cpp alone).
//  - route_plot: seed 000 Figs. 3-4, the route seen from above, dropped nodes small and grey,
//    kept nodes large and red, with a legend and a scale bar.
//  - study_plot: seed 000 Fig. 6, e_t and e_r against the distance from the reference node:
//    every repeat as a dot, the mean as a line, the thresholds dashed.
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "tnr/png_image.hpp"

namespace tnr::tools::prune_plot {

inline constexpr Rgb kRoute{170, 170, 170}, kDropped{120, 120, 120}, kKept{210, 30, 30}, kInk{20, 20, 20},
    kMean{20, 60, 200}, kSample{150, 170, 230}, kThreshold{0, 140, 0};

// A "nice" round length near `approx` (1, 2 or 5 times a power of ten).
inline double nice_length(double approx) {
  if (!(approx > 0)) return 1;
  const double p = std::pow(10.0, std::floor(std::log10(approx)));
  for (double m : {1.0, 2.0, 5.0})
    if (m * p >= approx) return m * p;
  return 10 * p;
}

inline std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

// `xy`: node positions (map frame, metres); `kept[i]`: whether node i is kept.
inline PngImage route_plot(const std::vector<Eigen::Vector2d>& xy, const std::vector<bool>& kept,
                           const std::string& title) {
  const int W = 1000, H = 800, margin = 60, legend = 70;
  PngImage img(W, H);
  Eigen::Vector2d lo(std::numeric_limits<double>::max(), std::numeric_limits<double>::max()), hi = -lo;
  for (const auto& p : xy) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  if (xy.empty()) lo = hi = Eigen::Vector2d::Zero();
  const double span = std::max({hi.x() - lo.x(), hi.y() - lo.y(), 1.0});
  const double scale = std::min((W - 2.0 * margin) / std::max(hi.x() - lo.x(), 1e-9),
                                (H - 2.0 * margin - legend) / std::max(hi.y() - lo.y(), 1e-9));
  const double s = std::min(scale, (W - 2.0 * margin) / span * 4);  // a straight route is not a line of pixels
  const Eigen::Vector2d mid = (lo + hi) / 2;
  const auto px = [&](const Eigen::Vector2d& p) {
    return std::pair<int, int>{static_cast<int>(std::lround(W / 2.0 + (p.x() - mid.x()) * s)),
                               static_cast<int>(std::lround((H + legend) / 2.0 - (p.y() - mid.y()) * s))};
  };
  for (std::size_t i = 0; i + 1 < xy.size(); ++i) {
    const auto [x0, y0] = px(xy[i]);
    const auto [x1, y1] = px(xy[i + 1]);
    img.line(x0, y0, x1, y1, kRoute);
  }
  std::size_t n_kept = 0;
  for (std::size_t i = 0; i < xy.size(); ++i) {
    const auto [x, y] = px(xy[i]);
    if (i < kept.size() && kept[i]) continue;
    img.circle(x, y, 2, kDropped);
  }
  for (std::size_t i = 0; i < xy.size(); ++i) {  // kept on top
    if (!(i < kept.size() && kept[i])) continue;
    const auto [x, y] = px(xy[i]);
    img.circle(x, y, 5, kKept);
    ++n_kept;
  }
  img.text(margin, 14, title, kInk, 2);
  img.circle(margin + 6, 48, 5, kKept);
  img.text(margin + 18, 44, "kept (" + std::to_string(n_kept) + ")", kInk, 1);
  img.circle(margin + 156, 48, 2, kDropped);
  img.text(margin + 168, 44, "dropped (" + std::to_string(xy.size() - n_kept) + ")", kInk, 1);
  // Scale bar, bottom left.
  const double bar_m = nice_length(150.0 / s);
  const int bar_px = static_cast<int>(std::lround(bar_m * s));
  img.fill_rect(margin, H - 30, margin + bar_px, H - 27, kInk);
  img.text(margin, H - 22, fmt("%g m", bar_m), kInk, 1);
  return img;
}

struct StudyPoint {
  double distance_m = 0, e_t = 0, e_r = 0;
};

// Two panels: e_t (top) and e_r (bottom) against distance. Values are clipped to the panel's
// range (the threshold times 5), as divergent runs would flatten the rest.
inline PngImage study_plot(const std::vector<StudyPoint>& samples, double eps_pos, double eps_angle,
                           const std::string& title) {
  const int W = 1000, H = 800, left = 80, right = 30, top = 50, gap = 60;
  const int panel_h = (H - top - gap - 50) / 2;
  PngImage img(W, H);
  double max_d = 0.2;
  for (const auto& p : samples) max_d = std::max(max_d, p.distance_m);
  img.text(left, 14, title, kInk, 2);
  const auto panel = [&](int y0, double y_max, const char* label, double eps, auto value) {
    const int x0 = left, x1 = W - right, y1 = y0 + panel_h;
    const auto X = [&](double d) { return x0 + static_cast<int>(std::lround((x1 - x0) * d / max_d)); };
    const auto Y = [&](double v) { return y1 - static_cast<int>(std::lround(panel_h * std::min(v, y_max) / y_max)); };
    img.line(x0, y1, x1, y1, kInk);
    img.line(x0, y0, x0, y1, kInk);
    for (int i = 0; i <= 4; ++i) {
      const double v = y_max * i / 4;
      img.line(x0 - 4, Y(v), x0, Y(v), kInk);
      img.text(4, Y(v) - 3, fmt("%.3g", v), kInk, 1);
    }
    const double step = nice_length(max_d / 8);
    for (double d = 0; d <= max_d + 1e-9; d += step) {
      img.line(X(d), y1, X(d), y1 + 4, kInk);
      img.text(X(d) - 6, y1 + 8, fmt("%g", d), kInk, 1);
    }
    for (int x = x0; x < x1; x += 8) img.line(x, Y(eps), std::min(x + 4, x1), Y(eps), kThreshold);
    for (const auto& p : samples) img.circle(X(p.distance_m), Y(value(p)), 1, kSample);
    // The mean per distance (samples come grouped by distance).
    int prev_x = -1, prev_y = -1;
    for (std::size_t i = 0; i < samples.size();) {
      std::size_t j = i;
      double sum = 0;
      while (j < samples.size() && samples[j].distance_m == samples[i].distance_m) sum += value(samples[j++]);
      const int x = X(samples[i].distance_m), y = Y(sum / static_cast<double>(j - i));
      if (prev_x >= 0) img.line(prev_x, prev_y, x, y, kMean);
      img.circle(x, y, 2, kMean);
      prev_x = x, prev_y = y;
      i = j;
    }
    img.text(x0 + 10, y0, label, kInk, 1);
  };
  panel(top, 5 * eps_pos, "e_t (m), eq. 6; dashed: eps_pos", eps_pos, [](const StudyPoint& p) { return p.e_t; });
  panel(top + panel_h + gap, 5 * eps_angle, "e_r (rad), eq. 7; dashed: eps_angle", eps_angle,
        [](const StudyPoint& p) { return p.e_r; });
  img.text(W / 2 - 100, H - 16, "distance from the reference node (m)", kInk, 1);
  return img;
}

}  // namespace tnr::tools::prune_plot
