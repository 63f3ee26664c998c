// Point-cloud readers for the offline tools (see cloud_files.hpp). Each reader works on the
// whole file in memory and checks every count against the bytes really there before it reads,
// so a truncated or lying header is refused with a reason instead of read past the end.
#include "tnr/cloud_files.hpp"

#include <algorithm>
#include <bit>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string_view>

#include "tnr/cloud_text.hpp"

namespace tnr::tools {
namespace {

using namespace cloud_text;

// Splits off the header: the lines up to and including `last` (a line starting with it).
// Returns the offset of the first data byte, or npos when the header never ends.
std::size_t header_end(const Bytes& data, std::string_view last, std::vector<std::string_view>& lines) {
  std::size_t pos = 0;
  while (pos < data.size()) {
    std::size_t nl = data.find('\n', pos);
    const bool at_end = nl == Bytes::npos;
    if (at_end) nl = data.size();
    const std::string_view line = trim(std::string_view(data).substr(pos, nl - pos));
    lines.push_back(line);
    pos = at_end ? data.size() : nl + 1;
    if (line.substr(0, last.size()) == last) return pos;
  }
  return Bytes::npos;
}

// ---- binary scalar types shared by PLY and PCD --------------------------------------------------

enum class Kind : std::uint8_t { Int, UInt, Float };
struct Scalar {
  Kind kind = Kind::Float;
  std::size_t size = 4;  // bytes: 1, 2, 4, 8
};

double load_scalar(const char* p, Scalar t, bool big_endian) {
  unsigned char b[8];
  std::memcpy(b, p, t.size);
  if (big_endian != (std::endian::native == std::endian::big)) std::reverse(b, b + t.size);
  switch (t.kind) {
    case Kind::Float:
      if (t.size == 4) { float f; std::memcpy(&f, b, 4); return f; }
      { double d; std::memcpy(&d, b, 8); return d; }
    case Kind::Int:
      switch (t.size) {
        case 1: { std::int8_t v; std::memcpy(&v, b, 1); return v; }
        case 2: { std::int16_t v; std::memcpy(&v, b, 2); return v; }
        case 4: { std::int32_t v; std::memcpy(&v, b, 4); return v; }
        default: { std::int64_t v; std::memcpy(&v, b, 8); return static_cast<double>(v); }
      }
    case Kind::UInt:
      switch (t.size) {
        case 1: { std::uint8_t v; std::memcpy(&v, b, 1); return v; }
        case 2: { std::uint16_t v; std::memcpy(&v, b, 2); return v; }
        case 4: { std::uint32_t v; std::memcpy(&v, b, 4); return v; }
        default: { std::uint64_t v; std::memcpy(&v, b, 8); return static_cast<double>(v); }
      }
  }
  return 0;
}

// ---- PLY (Greg Turk's format, as written by CloudCompare, PCL, Open3D and `tnr decode`) ---------

bool ply_type(std::string_view name, Scalar& t) {
  struct Entry { std::string_view name; Scalar t; };
  static constexpr Entry kTypes[] = {
      {"char", {Kind::Int, 1}},    {"int8", {Kind::Int, 1}},     {"uchar", {Kind::UInt, 1}},
      {"uint8", {Kind::UInt, 1}},  {"short", {Kind::Int, 2}},    {"int16", {Kind::Int, 2}},
      {"ushort", {Kind::UInt, 2}}, {"uint16", {Kind::UInt, 2}},  {"int", {Kind::Int, 4}},
      {"int32", {Kind::Int, 4}},   {"uint", {Kind::UInt, 4}},    {"uint32", {Kind::UInt, 4}},
      {"float", {Kind::Float, 4}}, {"float32", {Kind::Float, 4}}, {"double", {Kind::Float, 8}},
      {"float64", {Kind::Float, 8}}};
  for (const auto& e : kTypes)
    if (e.name == name) { t = e.t; return true; }
  return false;
}

struct PlyProperty {
  std::string name;
  Scalar type;
  bool is_list = false;
  Scalar count_type;  // lists: the type of the length prefix
};
struct PlyElement {
  std::string name;
  std::uint64_t count = 0;
  std::vector<PlyProperty> properties;
};

// Reads PLY rows one property at a time from either encoding.
class PlyCursor {
 public:
  PlyCursor(const Bytes& data, std::size_t pos, int encoding) : data_(data), pos_(pos), encoding_(encoding) {}
  // One value; false at the end of the data or on a token that is not a number.
  bool next(Scalar t, double& v) {
    if (encoding_ == 0) return next_token(v);
    if (data_.size() - pos_ < t.size) return false;
    v = load_scalar(data_.data() + pos_, t, encoding_ == 2);
    pos_ += t.size;
    return true;
  }
  std::size_t remaining() const { return data_.size() - pos_; }

 private:
  bool next_token(double& v) {
    while (pos_ < data_.size() && std::isspace(static_cast<unsigned char>(data_[pos_]))) ++pos_;
    const std::size_t b = pos_;
    while (pos_ < data_.size() && !std::isspace(static_cast<unsigned char>(data_[pos_]))) ++pos_;
    return pos_ > b && parse_double(std::string_view(data_).substr(b, pos_ - b), v);
  }
  const Bytes& data_;
  std::size_t pos_;
  int encoding_;  // 0 ascii, 1 little endian, 2 big endian
};

CloudFile read_ply(const Bytes& data) {
  CloudFile c;
  std::vector<std::string_view> lines;
  const std::size_t body = header_end(data, "end_header", lines);
  if (body == Bytes::npos) return c.error = "PLY: no end_header line (truncated or not a PLY header)", c;
  int encoding = -1;
  std::vector<PlyElement> elements;
  for (std::size_t i = 1; i + 1 < lines.size(); ++i) {
    const auto w = split_ws(lines[i]);
    if (w.empty() || w[0] == "comment" || w[0] == "obj_info") continue;
    if (w[0] == "format") {
      if (w.size() < 2) return c.error = "PLY: format line without an encoding", c;
      if (w[1] == "ascii") encoding = 0;
      else if (w[1] == "binary_little_endian") encoding = 1;
      else if (w[1] == "binary_big_endian") encoding = 2;
      else return c.error = "PLY: unknown format '" + std::string(w[1]) + "'", c;
    } else if (w[0] == "element") {
      PlyElement e;
      if (w.size() != 3 || !parse_size(w[2], e.count)) return c.error = "PLY: bad element line '" + std::string(lines[i]) + "'", c;
      e.name = std::string(w[1]);
      elements.push_back(std::move(e));
    } else if (w[0] == "property") {
      if (elements.empty()) return c.error = "PLY: property before any element", c;
      PlyProperty p;
      if (w.size() == 5 && w[1] == "list") {
        p.is_list = true;
        if (!ply_type(w[2], p.count_type) || !ply_type(w[3], p.type) || p.count_type.kind == Kind::Float)
          return c.error = "PLY: bad list property '" + std::string(lines[i]) + "'", c;
        p.name = std::string(w[4]);
      } else if (w.size() == 3 && ply_type(w[1], p.type)) {
        p.name = std::string(w[2]);
      } else {
        return c.error = "PLY: bad property line '" + std::string(lines[i]) + "'", c;
      }
      elements.back().properties.push_back(std::move(p));
    } else {
      return c.error = "PLY: unknown header line '" + std::string(lines[i]) + "'", c;
    }
  }
  if (encoding < 0) return c.error = "PLY: no format line", c;
  static constexpr const char* kEncodings[] = {"ply-ascii", "ply-binary_little_endian", "ply-binary_big_endian"};
  c.format = kEncodings[encoding];

  const PlyElement* vertex = nullptr;
  for (const auto& e : elements)
    if (e.name == "vertex") vertex = &e;
  if (vertex == nullptr) return c.error = "PLY: no vertex element", c;
  int ix[3] = {-1, -1, -1};
  for (std::size_t k = 0; k < vertex->properties.size(); ++k) {
    const auto& p = vertex->properties[k];
    for (int a = 0; a < 3; ++a)
      if (!p.is_list && p.name == std::string(1, static_cast<char>('x' + a))) ix[a] = static_cast<int>(k);
  }
  if (ix[0] < 0 || ix[1] < 0 || ix[2] < 0) return c.error = "PLY: the vertex element lacks an x, y or z property", c;

  PlyCursor cur(data, body, encoding);
  std::vector<double> row;
  for (const auto& e : elements) {
    // Rows without properties take no bytes: nothing to read, however many the header claims
    // (looping over a claimed 10^14 of them would hang).
    if (e.properties.empty()) continue;
    const bool is_vertex = &e == vertex;
    // Each row takes at least one byte (binary) or two (ascii: a digit and a blank): a count
    // beyond that is a lie, refused before it can size anything.
    if (e.count > cur.remaining())
      return c.error = "PLY: element '" + e.name + "' claims " + std::to_string(e.count) + " rows, more than the data holds", c;
    if (is_vertex) c.points.reserve(static_cast<std::size_t>(e.count));
    row.assign(e.properties.size(), 0.0);
    for (std::uint64_t r = 0; r < e.count; ++r) {
      for (std::size_t k = 0; k < e.properties.size(); ++k) {
        const auto& p = e.properties[k];
        double v = 0;
        if (p.is_list) {
          // Negated: an ascii count may be "nan", which no comparison refuses (and no cast takes).
          if (!cur.next(p.count_type, v) || !(v >= 0 && v <= static_cast<double>(cur.remaining())))
            return c.error = "PLY: truncated or bad list in element '" + e.name + "' row " + std::to_string(r), c;
          const auto n = static_cast<std::uint64_t>(v);
          for (std::uint64_t j = 0; j < n; ++j)
            if (!cur.next(p.type, v)) return c.error = "PLY: truncated data in element '" + e.name + "' row " + std::to_string(r), c;
          continue;
        }
        if (!cur.next(p.type, v))
          return c.error = "PLY: truncated or non-numeric data in element '" + e.name + "' row " + std::to_string(r), c;
        row[k] = v;
      }
      if (is_vertex) add_point(c, row[static_cast<std::size_t>(ix[0])], row[static_cast<std::size_t>(ix[1])],
                               row[static_cast<std::size_t>(ix[2])]);
    }
  }
  return c;
}

// ---- PCD (PCL's format: https://pointclouds.org/documentation/tutorials/pcd_file_format.html) ---

// LZF decompression (Marc Lehmann's liblzf, lzf_d.c), as PCL's binary_compressed uses it. Each
// control byte is a literal run (ctrl < 32: ctrl + 1 bytes follow) or a back reference
// (length ctrl >> 5, 7 = extended by the next byte, plus 2; offset ((ctrl & 31) << 8 | next) + 1
// back in the output). Every read and copy is bounds-checked: a corrupt stream is refused.
bool lzf_decompress(const unsigned char* in, std::size_t in_len, unsigned char* out, std::size_t out_len,
                    std::string& error) {
  std::size_t ip = 0, op = 0;
  while (ip < in_len) {
    const unsigned ctrl = in[ip++];
    if (ctrl < 32) {
      const std::size_t run = ctrl + 1;
      if (in_len - ip < run) return error = "LZF literal run past the end of the input", false;
      if (out_len - op < run) return error = "LZF output larger than the header says", false;
      std::memcpy(out + op, in + ip, run);
      ip += run;
      op += run;
      continue;
    }
    std::size_t len = ctrl >> 5;
    if (len == 7) {
      if (ip >= in_len) return error = "LZF back reference past the end of the input", false;
      len += in[ip++];
    }
    len += 2;
    if (ip >= in_len) return error = "LZF back reference past the end of the input", false;
    const std::size_t back = ((static_cast<std::size_t>(ctrl & 0x1f) << 8) | in[ip++]) + 1;
    if (back > op) return error = "LZF back reference before the start of the output", false;
    if (out_len - op < len) return error = "LZF output larger than the header says", false;
    // Byte by byte: a reference may overlap the bytes it produces (a run).
    for (std::size_t k = 0; k < len; ++k, ++op) out[op] = out[op - back];
  }
  if (op != out_len) return error = "LZF output shorter than the header says", false;
  return true;
}

struct PcdField {
  std::string name;
  Scalar type;
  std::uint64_t count = 1;
  std::size_t offset = 0;  // bytes into a point (binary) or values into a line (ascii)
};

CloudFile read_pcd(const Bytes& data) {
  CloudFile c;
  std::vector<std::string_view> lines;
  const std::size_t body = header_end(data, "DATA", lines);
  if (body == Bytes::npos) return c.error = "PCD: no DATA line (truncated or not a PCD header)", c;
  std::vector<PcdField> fields;
  std::vector<std::string_view> sizes, types, counts;
  std::uint64_t width = 0, height = 1, points = 0;
  bool have_width = false, have_points = false;
  std::string encoding;
  for (const auto line : lines) {
    const auto w = split_ws(line);
    if (w.empty() || w[0].front() == '#') continue;
    const std::vector<std::string_view> rest(w.begin() + 1, w.end());
    if (w[0] == "VERSION" || w[0] == "VIEWPOINT") continue;
    if (w[0] == "FIELDS" || w[0] == "COLUMNS") {
      for (const auto n : rest) fields.push_back({std::string(n), {}, 1, 0});
    } else if (w[0] == "SIZE") sizes = rest;
    else if (w[0] == "TYPE") types = rest;
    else if (w[0] == "COUNT") counts = rest;
    else if (w[0] == "WIDTH") { if (rest.size() != 1 || !parse_size(rest[0], width)) return c.error = "PCD: bad WIDTH", c; have_width = true; }
    else if (w[0] == "HEIGHT") { if (rest.size() != 1 || !parse_size(rest[0], height)) return c.error = "PCD: bad HEIGHT", c; }
    else if (w[0] == "POINTS") { if (rest.size() != 1 || !parse_size(rest[0], points)) return c.error = "PCD: bad POINTS", c; have_points = true; }
    else if (w[0] == "DATA") { if (rest.size() != 1) return c.error = "PCD: bad DATA line", c; encoding = std::string(rest[0]); }
    else return c.error = "PCD: unknown header line '" + std::string(line) + "'", c;
  }
  if (fields.empty()) return c.error = "PCD: no FIELDS line", c;
  if (sizes.size() != fields.size() || types.size() != fields.size() || (!counts.empty() && counts.size() != fields.size()))
    return c.error = "PCD: FIELDS, SIZE, TYPE and COUNT name different numbers of fields", c;
  if (!have_width) return c.error = "PCD: no WIDTH line", c;
  if (width != 0 && height > UINT64_MAX / width) return c.error = "PCD: WIDTH x HEIGHT overflows", c;
  if (!have_points) points = width * height;
  if (points != width * height) return c.error = "PCD: POINTS " + std::to_string(points) + " is not WIDTH x HEIGHT", c;
  std::size_t point_bytes = 0, point_values = 0;
  for (std::size_t k = 0; k < fields.size(); ++k) {
    auto& f = fields[k];
    std::uint64_t size = 0;
    if (!parse_size(sizes[k], size) || types[k].size() != 1) return c.error = "PCD: bad SIZE or TYPE of field " + f.name, c;
    const char t = types[k][0];
    f.type.size = static_cast<std::size_t>(size);
    if (t == 'F' && (size == 4 || size == 8)) f.type.kind = Kind::Float;
    else if (t == 'I' && (size == 1 || size == 2 || size == 4 || size == 8)) f.type.kind = Kind::Int;
    else if (t == 'U' && (size == 1 || size == 2 || size == 4 || size == 8)) f.type.kind = Kind::UInt;
    else return c.error = "PCD: field " + f.name + " has an unknown TYPE/SIZE " + std::string(types[k]) + "/" + std::string(sizes[k]), c;
    if (!counts.empty() && (!parse_size(counts[k], f.count) || f.count == 0 || f.count > 1u << 20))
      return c.error = "PCD: bad COUNT of field " + f.name, c;
    f.offset = encoding == "ascii" ? point_values : point_bytes;
    point_bytes += f.type.size * static_cast<std::size_t>(f.count);
    point_values += static_cast<std::size_t>(f.count);
  }
  const PcdField* axis[3] = {nullptr, nullptr, nullptr};
  for (const auto& f : fields)
    for (int a = 0; a < 3; ++a)
      if (f.name == std::string(1, static_cast<char>('x' + a))) axis[a] = &f;
  if (!axis[0] || !axis[1] || !axis[2]) return c.error = "PCD: no x, y or z field", c;

  if (encoding == "ascii") {
    c.format = "pcd-ascii";
    std::size_t pos = body;
    std::uint64_t n = 0;
    std::vector<std::string_view> w;
    while (n < points && pos < data.size()) {
      std::size_t nl = data.find('\n', pos);
      if (nl == Bytes::npos) nl = data.size();
      const std::string_view line = trim(std::string_view(data).substr(pos, nl - pos));
      pos = nl + 1;
      if (line.empty()) continue;
      w = split_ws(line);
      if (w.size() != point_values)
        return c.error = "PCD: point " + std::to_string(n) + " has " + std::to_string(w.size()) + " values, expected " + std::to_string(point_values), c;
      double xyz[3];
      for (int a = 0; a < 3; ++a)
        if (!parse_double(w[axis[a]->offset], xyz[a])) return c.error = "PCD: point " + std::to_string(n) + " is not numeric", c;
      add_point(c, xyz[0], xyz[1], xyz[2]);
      ++n;
    }
    if (n < points) return c.error = "PCD: truncated: " + std::to_string(n) + " of " + std::to_string(points) + " points", c;
    return c;
  }

  const char* raw = data.data() + body;
  std::size_t raw_len = data.size() - body;
  std::string unpacked;  // binary_compressed: the decompressed field-by-field arrays
  bool by_field = false;
  if (encoding == "binary") {
    c.format = "pcd-binary";
  } else if (encoding == "binary_compressed") {
    c.format = "pcd-binary_compressed";
    if (raw_len < 8) return c.error = "PCD: truncated: no compressed-size header", c;
    std::uint32_t packed = 0, size = 0;
    std::memcpy(&packed, raw, 4);  // little-endian, as PCL writes it on x86 / aarch64
    std::memcpy(&size, raw + 4, 4);
    if (packed > raw_len - 8) return c.error = "PCD: truncated: compressed data shorter than its header says", c;
    // LZF expands at most 88:1 (a 3-byte back reference writes 264 bytes): a larger claim is a
    // lie, refused before it can allocate up to 4 GiB.
    if (size > 88 * static_cast<std::uint64_t>(packed)) return c.error = "PCD: uncompressed size impossible for the compressed size", c;
    if (point_bytes != 0 && size / point_bytes < points) return c.error = "PCD: uncompressed size smaller than POINTS x point size", c;
    if (size != points * point_bytes) return c.error = "PCD: uncompressed size is not POINTS x point size", c;
    unpacked.resize(size);
    std::string why;
    if (!lzf_decompress(reinterpret_cast<const unsigned char*>(raw + 8), packed,
                        reinterpret_cast<unsigned char*>(unpacked.data()), size, why))
      return c.error = "PCD: corrupt compressed data: " + why, c;
    raw = unpacked.data();
    raw_len = unpacked.size();
    by_field = true;
  } else {
    return c.error = "PCD: unknown DATA encoding '" + encoding + "'", c;
  }
  if (point_bytes == 0 || raw_len / point_bytes < points)
    return c.error = "PCD: truncated: " + std::to_string(point_bytes ? raw_len / point_bytes : 0) + " of " + std::to_string(points) + " points", c;
  c.points.reserve(static_cast<std::size_t>(points));
  // binary: one point after another. binary_compressed: each field's array for all points, in
  // FIELDS order (PCL's writeBinaryCompressed), so field f of point i sits at
  // points x (bytes of the fields before f) + i x (bytes of f).
  for (std::uint64_t i = 0; i < points; ++i) {
    double xyz[3];
    for (int a = 0; a < 3; ++a) {
      const PcdField& f = *axis[a];
      const std::size_t fb = f.type.size * static_cast<std::size_t>(f.count);
      const std::size_t at = by_field ? static_cast<std::size_t>(points) * f.offset + static_cast<std::size_t>(i) * fb
                                      : static_cast<std::size_t>(i) * point_bytes + f.offset;
      xyz[a] = load_scalar(raw + at, f.type, false);
    }
    add_point(c, xyz[0], xyz[1], xyz[2]);
  }
  return c;
}

// ---- CSV (a header row naming the columns; `tnr decode --format csv` writes these) -------------

std::vector<std::string_view> split_commas(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t b = 0;
  for (;;) {
    const std::size_t e = line.find(',', b);
    out.push_back(trim(line.substr(b, e == std::string_view::npos ? std::string_view::npos : e - b)));
    if (e == std::string_view::npos) return out;
    b = e + 1;
  }
}

CloudFile read_csv(const Bytes& data) {
  CloudFile c;
  c.format = "csv";
  std::size_t pos = 0, line_no = 0;
  std::size_t ix[3] = {0, 0, 0}, columns = 0;
  bool have_header = false;
  while (pos < data.size()) {
    std::size_t nl = data.find('\n', pos);
    if (nl == Bytes::npos) nl = data.size();
    const std::string_view line = trim(std::string_view(data).substr(pos, nl - pos));
    pos = nl + 1;
    ++line_no;
    if (line.empty()) continue;
    const auto cells = split_commas(line);
    if (!have_header) {
      bool found[3] = {false, false, false};
      for (std::size_t k = 0; k < cells.size(); ++k) {
        std::string name(cells[k]);
        if (name.size() >= 2 && name.front() == '"' && name.back() == '"') name = name.substr(1, name.size() - 2);
        for (auto& ch : name) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
        for (int a = 0; a < 3; ++a)
          if (!found[a] && name == std::string(1, static_cast<char>('x' + a))) { ix[a] = k; found[a] = true; }
      }
      if (!found[0] || !found[1] || !found[2]) return c.error = "CSV: the header (line 1) names no x, y or z column", c;
      columns = cells.size();
      have_header = true;
      continue;
    }
    if (cells.size() != columns)
      return c.error = "CSV: line " + std::to_string(line_no) + " has " + std::to_string(cells.size()) + " columns, the header " + std::to_string(columns), c;
    double xyz[3];
    for (int a = 0; a < 3; ++a)
      if (!parse_double(cells[ix[a]], xyz[a])) return c.error = "CSV: line " + std::to_string(line_no) + ": not a number", c;
    add_point(c, xyz[0], xyz[1], xyz[2]);
  }
  if (!have_header) return c.error = "CSV: empty file, no header", c;
  return c;
}

bool ends_with(std::string_view s, std::string_view tail) {
  if (s.size() < tail.size()) return false;
  std::string low(s.substr(s.size() - tail.size()));
  for (auto& ch : low) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  return low == tail;
}

}  // namespace

CloudFile read_cloud(const std::string& source, const std::string& lidar_config) {
  if (source.rfind("pcap://", 0) == 0) return read_pcap_scan(source, lidar_config);
  CloudFile c;
  Bytes data;
  if (!read_all(source, data, c.error)) return c;
  // The content decides where it can (a PLY's magic, a PCD's header); the extension otherwise.
  const bool ply = data.rfind("ply\n", 0) == 0 || data.rfind("ply\r\n", 0) == 0;
  const bool pcd = ends_with(source, ".pcd") || data.rfind("# .PCD", 0) == 0 || data.rfind("VERSION", 0) == 0;
  CloudFile out;
  if (ply) out = read_ply(data);
  else if (ends_with(source, ".ply")) return c.error = source + ": PLY without the 'ply' magic line", c;
  else if (pcd) out = read_pcd(data);
  else if (ends_with(source, ".csv") || ends_with(source, ".txt")) out = read_csv(data);
  else return c.error = source + ": unknown cloud format (expected .ply, .pcd, .csv or pcap://FILE#N)", c;
  if (!out.ok()) {
    out.points.clear();
    out.error = source + ": " + out.error;
  }
  return out;
}

}  // namespace tnr::tools
