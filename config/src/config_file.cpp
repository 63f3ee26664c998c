#include "tnr/config/config_file.hpp"

#include <sstream>

namespace tnr::config {
namespace {

std::string describe(const YAML::Node& n) {
  if (!n.IsDefined() || n.IsNull()) return "nothing";
  if (n.IsScalar()) return "\"" + n.Scalar() + "\"";
  if (n.IsSequence()) return "a list";
  return "a mapping";
}

std::string range_text(double lo, double hi) {
  std::ostringstream s;
  s << '[' << lo << ", " << hi << ']';
  return s.str();
}

}  // namespace

ConfigError::ConfigError(std::string file, std::string key, std::string what)
    : std::runtime_error(file + ": " + (key.empty() ? "" : key + ": ") + what), file_(std::move(file)), key_(std::move(key)) {}

Section::Section(YAML::Node node, std::string file, std::string path)
    : node_(std::move(node)), file_(std::move(file)), path_(std::move(path)) {
  if (!node_.IsMap()) throw ConfigError(file_, path_, "expected a mapping, got " + describe(node_));
}

std::string Section::key_path(std::string_view key) const {
  return path_.empty() ? std::string(key) : path_ + "." + std::string(key);
}

void Section::error(std::string_view key, std::string_view what) const {
  throw ConfigError(file_, key_path(key), std::string(what));
}

bool Section::has(std::string_view key) const { return node_[std::string(key)].IsDefined(); }

YAML::Node Section::lookup(std::string_view key) {
  used_.emplace(key);
  return node_[std::string(key)];
}

double Section::real(std::string_view key, std::optional<double> fallback, double lo, double hi) {
  const YAML::Node n = lookup(key);
  const std::string expected = "expected a number in " + range_text(lo, hi);
  if (!n.IsDefined() || n.IsNull()) {
    if (!fallback) error(key, "missing; " + expected);
    return *fallback;
  }
  double v = 0;
  if (!n.IsScalar() || !YAML::convert<double>::decode(n, v)) error(key, expected + ", got " + describe(n));
  if (!(v >= lo && v <= hi)) error(key, expected + ", got " + describe(n));
  return v;
}

std::int64_t Section::integer(std::string_view key, std::optional<std::int64_t> fallback, std::int64_t lo,
                              std::int64_t hi) {
  const YAML::Node n = lookup(key);
  const std::string expected = "expected an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  if (!n.IsDefined() || n.IsNull()) {
    if (!fallback) error(key, "missing; " + expected);
    return *fallback;
  }
  long long v = 0;
  if (!n.IsScalar() || !YAML::convert<long long>::decode(n, v)) error(key, expected + ", got " + describe(n));
  if (v < lo || v > hi) error(key, expected + ", got " + describe(n));
  return v;
}

bool Section::flag(std::string_view key, std::optional<bool> fallback) {
  const YAML::Node n = lookup(key);
  if (!n.IsDefined() || n.IsNull()) {
    if (!fallback) error(key, "missing; expected true or false");
    return *fallback;
  }
  bool v = false;
  if (!n.IsScalar() || !YAML::convert<bool>::decode(n, v)) error(key, "expected true or false, got " + describe(n));
  return v;
}

std::string Section::text(std::string_view key, std::optional<std::string> fallback) {
  const YAML::Node n = lookup(key);
  if (!n.IsDefined() || n.IsNull()) {
    if (!fallback) error(key, "missing; expected a string");
    return *fallback;
  }
  if (!n.IsScalar()) error(key, "expected a string, got " + describe(n));
  return n.Scalar();
}

std::string Section::choice(std::string_view key, std::optional<std::string> fallback,
                            std::initializer_list<std::string_view> choices) {
  const std::string v = text(key, std::move(fallback));
  std::string list;
  for (std::string_view c : choices) {
    if (c == v) return v;
    list += (list.empty() ? "" : ", ") + std::string(c);
  }
  error(key, "expected one of " + list + ", got \"" + v + "\"");
}

std::filesystem::path Section::path_to(std::string_view key, std::optional<std::string> fallback) {
  const std::filesystem::path p = text(key, std::move(fallback));
  if (p.is_absolute()) return p;
  return std::filesystem::path(file_).parent_path() / p;
}

std::vector<double> Section::real_list(std::string_view key, std::size_t count, double lo, double hi) {
  const YAML::Node n = lookup(key);
  const std::string expected = "expected a list of " + std::to_string(count) + " numbers in " + range_text(lo, hi);
  if (!n.IsDefined() || !n.IsSequence() || n.size() != count) error(key, expected + ", got " + describe(n));
  std::vector<double> out;
  for (std::size_t i = 0; i < count; ++i) {
    double v = 0;
    if (!n[i].IsScalar() || !YAML::convert<double>::decode(n[i], v) || !(v >= lo && v <= hi))
      error(key, expected + ", got " + describe(n[i]) + " at position " + std::to_string(i));
    out.push_back(v);
  }
  return out;
}

std::vector<std::int64_t> Section::integer_list(std::string_view key, std::size_t count, std::int64_t lo,
                                               std::int64_t hi) {
  const YAML::Node n = lookup(key);
  const std::string expected = "expected a list of " + std::to_string(count) + " integers in [" +
                               std::to_string(lo) + ", " + std::to_string(hi) + "]";
  if (!n.IsDefined() || !n.IsSequence() || n.size() != count) error(key, expected + ", got " + describe(n));
  std::vector<std::int64_t> out;
  for (std::size_t i = 0; i < count; ++i) {
    long long v = 0;
    if (!n[i].IsScalar() || !YAML::convert<long long>::decode(n[i], v) || v < lo || v > hi)
      error(key, expected + ", got " + describe(n[i]) + " at position " + std::to_string(i));
    out.push_back(v);
  }
  return out;
}

Section Section::child(std::string_view key) {
  const YAML::Node n = lookup(key);
  if (!n.IsDefined()) error(key, "missing; expected a mapping");
  if (!n.IsMap()) error(key, "expected a mapping, got " + describe(n));
  return Section(n, file_, key_path(key));
}

std::optional<Section> Section::optional_child(std::string_view key) {
  const YAML::Node n = lookup(key);
  if (!n.IsDefined() || n.IsNull()) return std::nullopt;
  if (!n.IsMap()) error(key, "expected a mapping, got " + describe(n));
  return Section(n, file_, key_path(key));
}

std::vector<Section> Section::list(std::string_view key) {
  const YAML::Node n = lookup(key);
  if (!n.IsDefined()) error(key, "missing; expected a list");
  if (!n.IsSequence()) error(key, "expected a list, got " + describe(n));
  std::vector<Section> out;
  out.reserve(n.size());
  for (std::size_t i = 0; i < n.size(); ++i) {
    const std::string item = key_path(key) + "[" + std::to_string(i) + "]";
    if (!n[i].IsMap()) throw ConfigError(file_, item, "expected a mapping, got " + describe(n[i]));
    out.emplace_back(n[i], file_, item);
  }
  return out;
}

void Section::finish() const {
  for (const auto& kv : node_) {
    // A key that is a list or a mapping (`[a]: 1`) has no name: as<std::string>() would throw
    // YAML::TypedBadConversion past every caller that catches ConfigError.
    if (kv.first.IsSequence() || kv.first.IsMap())
      throw ConfigError(file_, path_, "a key that is not a name: " + describe(kv.first));
    const std::string k = kv.first.as<std::string>();
    if (!used_.contains(k)) throw ConfigError(file_, key_path(k), "unknown key");
  }
}

ConfigFile ConfigFile::load(const std::filesystem::path& file) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(file.string());
  } catch (const YAML::BadFile&) {
    throw ConfigError(file.string(), "", "cannot open the file");
  } catch (const YAML::Exception& e) {
    throw ConfigError(file.string(), "", "not valid YAML: " + e.msg + " (line " + std::to_string(e.mark.line + 1) +
                                             ", column " + std::to_string(e.mark.column + 1) + ")");
  }
  return ConfigFile(Section(root, file.string(), ""));
}

ConfigFile ConfigFile::parse(std::string_view yaml, const std::string& name) {
  YAML::Node root;
  try {
    root = YAML::Load(std::string(yaml));
  } catch (const YAML::Exception& e) {
    throw ConfigError(name, "", "not valid YAML: " + e.msg + " (line " + std::to_string(e.mark.line + 1) + ")");
  }
  return ConfigFile(Section(root, name, ""));
}

}  // namespace tnr::config
