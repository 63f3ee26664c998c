#pragma once
// Validated YAML configuration. Every read names what it expects; any mistake (unknown key,
// wrong type, value out of range, unknown choice) throws ConfigError with the file, the key's
// full path and what was expected, e.g.
//   config/hdl32e.yaml: decoder.min_range: expected a number in [0, 130], got "-1"
// Configuration is read at start-up only, so exceptions stay off the real-time path.
#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <filesystem>
#include <initializer_list>
#include <memory>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace tnr::config {

class ConfigError : public std::runtime_error {
 public:
  ConfigError(std::string file, std::string key, std::string what);
  const std::string& file() const noexcept { return file_; }
  const std::string& key() const noexcept { return key_; }

 private:
  std::string file_, key_;
};

// A mapping in a YAML file. Reads record which keys were used; finish() rejects the rest.
class Section {
 public:
  Section(YAML::Node node, std::string file, std::string path);

  bool has(std::string_view key) const;

  // Scalars: without a default the key is required.
  double real(std::string_view key, std::optional<double> fallback, double lo, double hi);
  std::int64_t integer(std::string_view key, std::optional<std::int64_t> fallback, std::int64_t lo, std::int64_t hi);
  bool flag(std::string_view key, std::optional<bool> fallback);
  std::string text(std::string_view key, std::optional<std::string> fallback);
  // One of `choices`.
  std::string choice(std::string_view key, std::optional<std::string> fallback,
                     std::initializer_list<std::string_view> choices);
  // A file path, resolved relative to the folder of the file being read.
  std::filesystem::path path_to(std::string_view key, std::optional<std::string> fallback);

  // A required list of exactly `count` numbers, each in [lo, hi].
  std::vector<double> real_list(std::string_view key, std::size_t count, double lo, double hi);
  // A required list of exactly `count` integers, each in [lo, hi].
  std::vector<std::int64_t> integer_list(std::string_view key, std::size_t count, std::int64_t lo, std::int64_t hi);

  Section child(std::string_view key);  // a required nested mapping
  std::optional<Section> optional_child(std::string_view key);
  std::vector<Section> list(std::string_view key);  // a required sequence of mappings

  // Throws for any key that no read asked for (typos must not pass silently).
  void finish() const;

  const std::string& file() const noexcept { return file_; }
  std::string key_path(std::string_view key) const;
  [[noreturn]] void error(std::string_view key, std::string_view what) const;

 private:
  YAML::Node lookup(std::string_view key);
  YAML::Node node_;
  std::string file_, path_;
  std::set<std::string, std::less<>> used_;
};

// A loaded YAML file whose root is a mapping.
class ConfigFile {
 public:
  static ConfigFile load(const std::filesystem::path& file);  // throws ConfigError
  static ConfigFile parse(std::string_view yaml, const std::string& name);
  Section& root() noexcept { return *root_; }

 private:
  explicit ConfigFile(Section root) : root_(std::make_unique<Section>(std::move(root))) {}
  std::unique_ptr<Section> root_;
};

}  // namespace tnr::config
