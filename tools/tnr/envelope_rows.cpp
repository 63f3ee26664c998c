#include "tnr/envelope_rows.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>

#include "tnr/atomic_file.hpp"
#include "tnr/text_fields.hpp"

namespace tnr::tools {
namespace {

using loc::envelope::Descriptor;
using loc::envelope::kDescriptors;
constexpr const char* kFixed = "t,node,offset_m,curvature_per_m,quality,success,position_error_m";
constexpr std::size_t kFixedColumns = 7;

std::string header() {
  std::string h = kFixed;
  for (const Descriptor d : kDescriptors)
    for (std::size_t i = 0; i < loc::envelope::descriptor_size(d); ++i)
      h.append(1, ',').append(loc::envelope::to_string(d)).append(1, '_').append(std::to_string(i));  // not "," + ...: GCC 12's -Wrestrict false positive
  return h;
}

}  // namespace

bool write_envelope_rows(const std::string& file, const std::vector<EnvelopeRow>& rows, std::string& error) {
  std::string text = header() + "\n";
  char buf[64];
  for (const EnvelopeRow& r : rows) {
    std::snprintf(buf, sizeof buf, "%.6f,%u,%.5f,%.6f,%.5f,%d,%.5f", r.t, r.node, r.offset_m, r.curvature_per_m, r.quality,
                  r.success ? 1 : 0, r.position_error_m);
    text += buf;
    for (const Descriptor d : kDescriptors)
      for (const double v : r.appearance_by(d)) {
        std::snprintf(buf, sizeof buf, ",%.6g", v);
        text += buf;
      }
    text += '\n';
  }
  return write_file_atomically(file, text, error);
}

bool read_envelope_rows(const std::string& file, std::vector<EnvelopeRow>& rows, std::string& error) {
  std::ifstream in(file);
  if (!in) return error = "cannot read " + file, false;
  std::string line;
  std::getline(in, line);
  if (line != header()) return error = file + ": not an envelope DATA.csv (its header differs from `tnr envelope data`'s)", false;
  const std::size_t before = rows.size();
  std::size_t expected = kFixedColumns;
  for (const Descriptor d : kDescriptors) expected += loc::envelope::descriptor_size(d);
  for (std::size_t row_number = 2; std::getline(in, line); ++row_number) {
    std::vector<double> v;
    for (const std::string_view cell : text::split(line, ',')) {
      double x = 0;
      if (!text::parse_double(cell, x) || !std::isfinite(x))
        return error = file + ":" + std::to_string(row_number) + ": not a finite number: \"" + std::string(cell) + "\"", false;
      v.push_back(x);
    }
    if (v.size() != expected)
      return error = file + ":" + std::to_string(row_number) + ": " + std::to_string(v.size()) + " columns, not " +
                     std::to_string(expected), false;
    EnvelopeRow r;
    r.t = v[0];
    r.node = static_cast<std::uint32_t>(v[1]);
    r.offset_m = v[2], r.curvature_per_m = v[3], r.quality = v[4], r.success = v[5] != 0, r.position_error_m = v[6];
    std::size_t k = kFixedColumns;
    for (const Descriptor d : kDescriptors) {
      const std::size_t n = loc::envelope::descriptor_size(d);
      r.appearance[static_cast<std::size_t>(d)].assign(v.begin() + static_cast<std::ptrdiff_t>(k), v.begin() + static_cast<std::ptrdiff_t>(k + n));
      k += n;
    }
    rows.push_back(std::move(r));
  }
  if (rows.size() == before) return error = file + ": no rows", false;
  return true;
}

loc::envelope::TrainingSet training_set(const std::vector<EnvelopeRow>& rows, Descriptor d) {
  const std::size_t na = loc::envelope::descriptor_size(d);
  loc::envelope::TrainingSet s;
  s.X.resize(static_cast<Eigen::Index>(rows.size()), static_cast<Eigen::Index>(na + 2));
  s.y.resize(static_cast<Eigen::Index>(rows.size()));
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const auto row = static_cast<Eigen::Index>(i);
    const std::vector<double>& a = rows[i].appearance_by(d);
    for (std::size_t k = 0; k < na; ++k) s.X(row, static_cast<Eigen::Index>(k)) = a[k];
    s.X(row, static_cast<Eigen::Index>(na)) = rows[i].offset_m;       // d
    s.X(row, static_cast<Eigen::Index>(na + 1)) = rows[i].curvature_per_m;  // c
    s.y(row) = rows[i].quality;
  }
  return s;
}

}  // namespace tnr::tools
