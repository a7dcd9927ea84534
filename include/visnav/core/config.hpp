#pragma once
// Strict YAML configuration reading. Every section lists its valid keys; an unknown key is an
// error naming the file, the line and the nearest valid key. Values are checked for type, range
// and finiteness, and errors name where the value came from.
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <initializer_list>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "visnav/core/error.hpp"

namespace visnav::core {

/// Edit distance, used to suggest the nearest valid key.
std::size_t edit_distance(std::string_view a, std::string_view b);
/// The candidate closest to `word` (empty if none is reasonably close).
std::string nearest_word(std::string_view word, const std::vector<std::string>& candidates);

class ConfigNode {
 public:
  ConfigNode() = default;
  ConfigNode(YAML::Node node, std::string file, std::string path)
      : node_(std::move(node)), file_(std::move(file)), path_(std::move(path)) {}

  /// Parses a YAML file; a missing or malformed file is a visnav::Error naming it.
  static ConfigNode load_file(const std::string& file);
  static ConfigNode load_string(const std::string& text, const std::string& name);

  /// Applies `--set a.b.c=value` overrides (value parsed as YAML) to this (root) node.
  void apply_override(const std::string& assignment);

  bool defined() const { return node_.IsDefined() && !node_.IsNull(); }
  bool has(const std::string& key) const { return node_.IsMap() && node_[key].IsDefined(); }
  bool is_map() const { return node_.IsMap(); }
  bool is_sequence() const { return node_.IsSequence(); }
  std::size_t size() const { return node_.size(); }
  const YAML::Node& yaml() const { return node_; }
  const std::string& file() const { return file_; }
  const std::string& path() const { return path_; }

  /// "file:line: key" for messages.
  std::string where() const;
  std::string where(const std::string& key) const;

  /// A child map entry (possibly undefined) or a sequence element.
  ConfigNode child(const std::string& key) const;
  ConfigNode at(std::size_t i) const;
  /// Map keys in document order.
  std::vector<std::string> keys() const;

  /// Rejects keys not in `allowed`, naming the nearest valid key. Also rejects a non-map node.
  void check_keys(std::initializer_list<std::string_view> allowed) const;
  void check_keys(const std::vector<std::string>& allowed) const;

  template <typename T>
  T get(const std::string& key, const T& fallback) const {
    if (!has(key) || node_[key].IsNull()) return fallback;
    return require<T>(key);
  }

  template <typename T>
  T require(const std::string& key) const {
    if (!has(key)) fail("{}: missing required key '{}'", where(), qualified(key));
    return as<T>(node_[key], key);
  }

  /// A finite number in [lo, hi].
  double number(const std::string& key, double fallback,
                double lo = -std::numeric_limits<double>::infinity(),
                double hi = std::numeric_limits<double>::infinity()) const;
  int integer(const std::string& key, int fallback, int lo = std::numeric_limits<int>::min(),
              int hi = std::numeric_limits<int>::max()) const;
  /// A string that must be one of `choices`.
  std::string choice(const std::string& key, const std::string& fallback,
                     std::initializer_list<std::string_view> choices) const;
  /// A fixed-length list of finite numbers.
  std::vector<double> numbers(const std::string& key, std::vector<double> fallback,
                              std::size_t expected_size) const;

  /// Value of this node itself.
  template <typename T>
  T value() const {
    return as<T>(node_, path_);
  }

 private:
  /// The name of a map key; visnav::Error if it is not a scalar.
  std::string key_name(const YAML::Node& key) const;
  std::string qualified(const std::string& key) const {
    return path_.empty() ? key : path_ + "." + key;
  }
  template <typename T>
  T as(const YAML::Node& n, const std::string& key) const {
    try {
      T v = n.as<T>();
      if constexpr (std::is_floating_point_v<T>) {
        if (!std::isfinite(v))
          fail("{}: '{}' must be a finite number, got {}", where(key), qualified(key), v);
      }
      return v;
    } catch (const YAML::Exception&) {
      fail("{}: '{}' has the wrong type (got '{}')", where(key), qualified(key),
           n.IsScalar() ? n.Scalar() : std::string(n.IsSequence() ? "a list" : "a map"));
    }
  }

  YAML::Node node_;
  std::string file_;
  std::string path_;
};

}  // namespace visnav::core

// Every module uses these: visible as visnav::ConfigNode too (docs/architecture.md, Names).
namespace visnav {
using core::ConfigNode;
using core::edit_distance;
using core::nearest_word;
}  // namespace visnav
