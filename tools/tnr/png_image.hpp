#pragma once
// An RGB image drawn in memory and written as PNG (libpng): the elevation map and the prune
// plot. Offline tools only. Text is a built-in 5x7 bitmap font (legends, scale bars).
#include <cstdint>
#include <string>
#include <vector>

namespace tnr::tools {

struct Rgb {
  std::uint8_t r = 0, g = 0, b = 0;
};

class PngImage {
 public:
  PngImage(int width, int height, Rgb background = {255, 255, 255});
  int width() const noexcept { return width_; }
  int height() const noexcept { return height_; }
  void set(int x, int y, Rgb c) noexcept;  // clipped
  Rgb get(int x, int y) const noexcept;
  void fill_rect(int x0, int y0, int x1, int y1, Rgb c) noexcept;   // inclusive, clipped
  void line(int x0, int y0, int x1, int y1, Rgb c) noexcept;        // Bresenham, clipped
  void circle(int cx, int cy, int radius, Rgb c, bool filled = true) noexcept;
  void text(int x, int y, const std::string& s, Rgb c, int scale = 1) noexcept;  // top-left at x,y
  // Empty on success; else why the file could not be written.
  std::string write(const std::string& path) const;

 private:
  int width_, height_;
  std::vector<Rgb> pixels_;
};

}  // namespace tnr::tools
