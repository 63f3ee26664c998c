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
constexpr const char* kPairFixed = "l,k,distance_m,curvature_per_m,quality,localises,max_e_t_m";
constexpr std::size_t kFixedColumns = 7;

std::string header(RowTarget target) {
  std::string h = target == RowTarget::Repeat ? kFixed : kPairFixed;
  for (const Descriptor d : kDescriptors)
    for (std::size_t i = 0; i < loc::envelope::descriptor_size(d); ++i)
      h.append(1, ',').append(loc::envelope::to_string(d)).append(1, '_').append(std::to_string(i));  // not "," + ...: GCC 12's -Wrestrict false positive
  return h;
}

}  // namespace

const char* to_string(RowTarget t) noexcept { return t == RowTarget::Repeat ? "repeat" : "localises"; }

bool write_envelope_rows(const std::string& file, const std::vector<EnvelopeRow>& rows, std::string& error) {
  const RowTarget target = rows.empty() ? RowTarget::Repeat : rows.front().target;
  for (const EnvelopeRow& r : rows)
    if (r.target != target) return error = file + ": repeat rows and LOCALISES rows cannot share a file", false;
  std::string text = header(target) + "\n";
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
  RowTarget target = RowTarget::Repeat;
  if (line == header(RowTarget::Localises)) target = RowTarget::Localises;
  else if (line != header(RowTarget::Repeat))
    return error = file + ": not an envelope DATA.csv or PAIRS.csv (its header differs from `tnr envelope data`'s)", false;
  if (!rows.empty() && rows.front().target != target)
    return error = file + ": " + to_string(target) + " rows, after " + to_string(rows.front().target) + " rows from another file", false;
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
    r.target = target;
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

namespace tnr::tools {

bool describe_node(mapping::MapReader& reader, const loc::TaughtPath& route, std::size_t index, EnvelopeRow& place,
                   std::string& error) {
  const mapping::NodeInfo& info = reader.nodes()[index];
  mapping::MapNode node;
  if (const mapping::MapStatus st = reader.load_node(info.id, node); !st) return error = st.error, false;
  for (const Descriptor d : kDescriptors) place.appearance[static_cast<std::size_t>(d)] = loc::envelope::describe(node.local_map, d);
  const NodeStation at = node_station(reader, route, index);
  place.curvature_per_m = route.direction_at(at.along_m, at.span, 1.0).curvature_per_m;
  return true;
}

NodeStation node_station(const mapping::MapReader& reader, const loc::TaughtPath& route, std::size_t index) {
  const Eigen::Vector2d at = reader.nodes()[index].pose.translation().head<2>();
  const std::size_t span = route.span_count() == reader.nodes().size() ? index : 0;
  return {span, route.locate_in_span(at, route.locate(at).along_track, span).along_track};
}

std::vector<double> chain_distances(const mapping::MapReader& reader) {
  std::vector<const mapping::MapEdge*> chain;
  std::string error;
  const auto& n = reader.nodes();
  const bool is_chain = mapping::chain_edges(reader, chain, error);
  std::vector<double> d(n.size(), 0.0);
  for (std::size_t i = 1; i < n.size(); ++i) {  // not a chain: the nodes' own positions
    const Eigen::Vector3d step =
        is_chain ? Eigen::Vector3d(chain[i - 1]->T_from_to.translation()) : Eigen::Vector3d(n[i].pose.translation() - n[i - 1].pose.translation());
    d[i] = d[i - 1] + step.norm();
  }
  return d;
}

}  // namespace tnr::tools
