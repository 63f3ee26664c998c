// A rigid transform in a text file: 16 numbers, row-major (cloud_files.hpp).
#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "tnr/cloud_text.hpp"

namespace tnr::tools {

using namespace cloud_text;

TransformFile read_transform(const std::string& path) {
  TransformFile t;
  Bytes text;
  if (!read_all(path, text, t.error)) return t;
  std::replace(text.begin(), text.end(), ',', ' ');
  const auto words = split_ws(text);
  if (words.size() != 16) return t.error = path + ": expected 16 numbers (a 4x4 matrix), found " + std::to_string(words.size()), t;
  Eigen::Matrix4d T;
  for (int k = 0; k < 16; ++k) {
    double v = 0;
    if (!parse_double(words[static_cast<std::size_t>(k)], v) || !std::isfinite(v))
      return t.error = path + ": '" + std::string(words[static_cast<std::size_t>(k)]) + "' is not a finite number", t;
    T(k / 4, k % 4) = v;
  }
  if (T(3, 0) != 0 || T(3, 1) != 0 || T(3, 2) != 0 || T(3, 3) != 1)
    return t.error = path + ": not a rigid transform: the last row is not 0 0 0 1", t;
  const Eigen::Matrix3d R = T.topLeftCorner<3, 3>();
  const double ortho = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (ortho > 1e-3) return t.error = path + ": not a rigid transform: the rotation is not orthonormal (|R'R - I| = " + std::to_string(ortho) + ")", t;
  if (R.determinant() < 0) return t.error = path + ": not a rigid transform: the rotation is a reflection (det < 0)", t;
  t.T = T;
  return t;
}

std::string format_transform(const Eigen::Matrix4d& T) {
  std::string out;
  char buf[160];
  for (int r = 0; r < 4; ++r) {
    std::snprintf(buf, sizeof buf, "%.9g %.9g %.9g %.9g\n", T(r, 0), T(r, 1), T(r, 2), T(r, 3));
    out += buf;
  }
  return out;
}

}  // namespace tnr::tools
