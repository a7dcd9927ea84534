#pragma once
// A config section declared once. Each key is one line of a ConfigTable: its name, where its
// value goes (a member, or a callable returning a reference), its type and range, its unit and
// one line of doc. From the table come the strict reader (an unknown key is an error naming the
// file, the line and the nearest key; values are checked for type, range and finiteness), the
// section's JSON Schema and, from the schema, the docs' key table. Nothing else lists the keys.
//
//   static const ConfigTable<Options> keys = ConfigTable<Options>()
//       .number("max_v", &Options::max_v, 0.01, 10, "m/s", "forward speed limit")
//       .degrees("half_fov_deg", &Options::half_fov, 1, 89, "the camera's half field of view");
//   keys.read(node, options);  // absent keys keep the value options had
#include <array>
#include <cmath>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "visnav/core/config.hpp"

namespace visnav::core {

/// The docs' key table of a section's JSON Schema (as ConfigTable::schema makes it): one row per
/// key (nested sections and list items as dotted rows), columns key, type, range, unit, default,
/// meaning. `prefix` is written before each key (e.g. "controller.").
std::string config_key_table(const nlohmann::ordered_json& schema, const std::string& prefix = "");

/// A value as JSON for a schema's default (absent when not finite: null).
nlohmann::ordered_json config_default(double v);

template <typename T>
class ConfigTable {
 public:
  using Check = std::function<void(const ConfigNode& section, const T& value)>;
  /// The type `access` refers to.
  template <typename A>
  using Member = std::remove_cvref_t<std::invoke_result_t<A, T&>>;

  ConfigTable() = default;

  /// Reads the keys present in `node` into `out` in table order (absent keys keep their value)
  /// after rejecting unknown ones, then runs the checks. An absent node changes nothing.
  void read(const ConfigNode& node, T& out) const {
    if (!node.defined()) {
      for (const auto& k : keys_)
        if (k.required) fail("{}: missing section '{}' (it needs '{}')", node.file(), node.path(),
                             k.name);
      return;
    }
    node.check_keys(names());
    for (const auto& k : keys_) {
      if (k.required && !node.has(k.name))
        fail("{}: missing required key '{}'", node.where(), qualified(node, k.name));
      k.read(node, out);
    }
    for (const auto& c : checks_) c(node, out);
  }

  /// The section's JSON Schema (draft 2020-12): an object of exactly these keys, each with its
  /// type, bounds, unit ("x-unit"), doc ("description") and its value in `defaults` ("default").
  nlohmann::ordered_json schema(const T& defaults = T{}) const {
    nlohmann::ordered_json properties = nlohmann::ordered_json::object();
    std::vector<std::string> required;
    for (const auto& k : keys_) {
      nlohmann::ordered_json p = k.schema;
      p["description"] = k.doc;
      if (!k.unit.empty()) p["x-unit"] = k.unit;
      if (k.default_text) {
        p["x-default"] = *k.default_text;
      } else if (k.value) {
        if (nlohmann::ordered_json v = k.value(defaults); !v.is_null()) p["default"] = std::move(v);
      }
      if (k.nested) p = k.nested(defaults, std::move(p));
      if (k.required) required.push_back(k.name);
      properties[k.name] = std::move(p);
    }
    nlohmann::ordered_json s = {{"type", "object"}, {"additionalProperties", false},
                        {"properties", std::move(properties)}};
    if (!required.empty()) s["required"] = required;
    return s;
  }

  std::vector<std::string> names() const {
    std::vector<std::string> n;
    for (const auto& k : keys_) n.push_back(k.name);
    return n;
  }

  // ---- keys. `access` is a pointer to a member of T or a callable T& -> V&.

  /// A finite number in [lo, hi].
  template <typename A>
  ConfigTable& number(std::string name, A access, double lo, double hi, std::string unit,
                      std::string doc) {
    Key k = make(std::move(name), std::move(unit), std::move(doc), number_schema(lo, hi));
    k.read = [n = k.name, access, lo, hi](const ConfigNode& s, T& t) {
      if (!given(s, n)) return;  // the value kept need not be in range (e.g. stop_s = inf)
      auto& v = std::invoke(access, t);
      v = s.number(n, v, lo, hi);
    };
    k.value = [access](const T& t) { return config_default(std::invoke(access, mut(t))); };
    return add(std::move(k));
  }

  /// An angle written in degrees, kept in radians.
  template <typename A>
  ConfigTable& degrees(std::string name, A access, double lo, double hi, std::string doc) {
    Key k = make(std::move(name), "deg", std::move(doc), number_schema(lo, hi));
    k.read = [n = k.name, access, lo, hi](const ConfigNode& s, T& t) {
      if (!given(s, n)) return;
      auto& v = std::invoke(access, t);
      v = s.number(n, 0.0, lo, hi) * M_PI / 180.0;
    };
    k.value = [access](const T& t) {
      return config_default(std::invoke(access, mut(t)) * 180.0 / M_PI);
    };
    return add(std::move(k));
  }

  /// An integer in [lo, hi] (any integral member).
  template <typename A>
  ConfigTable& integer(std::string name, A access, int lo, int hi, std::string unit,
                       std::string doc) {
    nlohmann::ordered_json sc = {{"type", "integer"}, {"minimum", lo}, {"maximum", hi}};
    Key k = make(std::move(name), std::move(unit), std::move(doc), std::move(sc));
    k.read = [n = k.name, access, lo, hi](const ConfigNode& s, T& t) {
      if (!given(s, n)) return;
      auto& v = std::invoke(access, t);
      using V = std::remove_reference_t<decltype(v)>;
      v = static_cast<V>(s.integer(n, static_cast<int>(v), lo, hi));
    };
    k.value = [access](const T& t) {
      return nlohmann::ordered_json(static_cast<long long>(std::invoke(access, mut(t))));
    };
    return add(std::move(k));
  }

  /// true or false.
  template <typename A>
  ConfigTable& flag(std::string name, A access, std::string doc) {
    Key k = make(std::move(name), "", std::move(doc), {{"type", "boolean"}});
    k.read = [n = k.name, access](const ConfigNode& s, T& t) {
      bool& v = std::invoke(access, t);
      v = s.get<bool>(n, v);
    };
    k.value = [access](const T& t) { return nlohmann::ordered_json(std::invoke(access, mut(t))); };
    return add(std::move(k));
  }

  /// Any string (a name, a file).
  template <typename A>
  ConfigTable& text(std::string name, A access, std::string doc) {
    Key k = make(std::move(name), "", std::move(doc), {{"type", "string"}});
    k.read = [n = k.name, access](const ConfigNode& s, T& t) {
      std::string& v = std::invoke(access, t);
      v = s.get<std::string>(n, v);
    };
    k.value = [access](const T& t) { return nlohmann::ordered_json(std::invoke(access, mut(t))); };
    return add(std::move(k));
  }

  /// One of named values, kept as the value (an enum, a bool, ...).
  template <typename A>
  ConfigTable& named(std::string name, A access,
                     std::vector<std::pair<std::string, Member<A>>> values, std::string doc) {
    nlohmann::ordered_json names = nlohmann::ordered_json::array();
    for (const auto& [n, v] : values) names.push_back(n);
    Key k = make(std::move(name), "", std::move(doc), {{"type", "string"}, {"enum", names}});
    k.read = [n = k.name, access, values](const ConfigNode& s, T& t) {
      if (!given(s, n)) return;
      const std::string word = s.require<std::string>(n);
      for (const auto& [w, v] : values)
        if (w == word) {
          std::invoke(access, t) = v;
          return;
        }
      std::vector<std::string> words;
      for (const auto& wv : values) words.push_back(wv.first);
      fail("{}: '{}' = '{}' is not one of: {}", s.where(n), qualified(s, n), word,
           fmt::join(words, ", "));
    };
    k.value = [access, values](const T& t) {
      for (const auto& [w, v] : values)
        if (v == std::invoke(access, mut(t))) return nlohmann::ordered_json(w);
      return nlohmann::ordered_json();
    };
    return add(std::move(k));
  }

  /// A string member that must be one of `words`.
  template <typename A>
  ConfigTable& choice(std::string name, A access, const std::vector<std::string>& words,
                      std::string doc) {
    std::vector<std::pair<std::string, std::string>> values;
    for (const auto& w : words) values.emplace_back(w, w);
    return named(std::move(name), access, std::move(values), std::move(doc));
  }

  /// A fixed-length list of finite numbers in [lo, hi] (an Eigen vector, a std::array or a
  /// std::vector of `size`).
  template <typename A>
  ConfigTable& numbers(std::string name, A access, std::size_t size, double lo, double hi,
                       std::string unit, std::string doc) {
    nlohmann::ordered_json sc = {{"type", "array"},
                         {"items", number_schema(lo, hi)},
                         {"minItems", size},
                         {"maxItems", size}};
    Key k = make(std::move(name), std::move(unit), std::move(doc), std::move(sc));
    k.read = [n = k.name, access, size, lo, hi](const ConfigNode& s, T& t) {
      if (!s.has(n)) return;
      auto& v = std::invoke(access, t);
      const std::vector<double> got = s.numbers(n, {}, size);
      for (double x : got)
        if (x < lo || x > hi)
          fail("{}: '{}' values must be in [{}, {}], got {}", s.where(n), qualified(s, n), lo, hi,
               x);
      assign(v, got);
    };
    k.value = [access](const T& t) {
      const auto& v = std::invoke(access, mut(t));
      nlohmann::ordered_json a = nlohmann::ordered_json::array();
      for (std::size_t i = 0; i < static_cast<std::size_t>(v.size()); ++i) a.push_back(v[i]);
      return a;
    };
    return add(std::move(k));
  }

  /// A nested section, read by its own table.
  template <typename A, typename S>
  ConfigTable& section(std::string name, A access, ConfigTable<S> table, std::string doc) {
    Key k = make(std::move(name), "", std::move(doc), {});
    k.read = [n = k.name, access, table](const ConfigNode& s, T& t) {
      table.read(s.child(n), std::invoke(access, t));
    };
    k.nested = [access, table](const T& t, nlohmann::ordered_json p) {
      nlohmann::ordered_json sub = table.schema(std::invoke(access, mut(t)));
      sub["description"] = p["description"];
      return sub;
    };
    return add(std::move(k));
  }

  /// A nested section that is absent unless given (a std::optional member).
  template <typename A, typename S>
  ConfigTable& optional_section(std::string name, A access, ConfigTable<S> table,
                                std::string doc) {
    Key k = make(std::move(name), "", std::move(doc), {});
    k.read = [n = k.name, access, table](const ConfigNode& s, T& t) {
      const ConfigNode c = s.child(n);
      if (!c.defined()) return;
      auto& v = std::invoke(access, t);
      v.emplace();
      table.read(c, *v);
    };
    k.nested = [table](const T&, nlohmann::ordered_json p) {
      nlohmann::ordered_json sub = table.schema();
      sub["description"] = p["description"];
      return sub;
    };
    return add(std::move(k));
  }

  /// A list of sections, each read by `table` into a fresh item (a given list replaces the
  /// default one).
  template <typename A, typename S>
  ConfigTable& list(std::string name, A access, ConfigTable<S> table, std::string doc,
                    std::size_t min_items = 0) {
    Key k = make(std::move(name), "", std::move(doc), {});
    k.read = [n = k.name, access, table, min_items](const ConfigNode& s, T& t) {
      if (!s.has(n)) return;
      const ConfigNode l = s.child(n);
      if (!l.is_sequence() || l.size() < min_items)
        fail("{}: '{}' must be a list{}", l.where(), l.path(),
             min_items ? fmt::format(" of at least {} items", min_items) : std::string());
      auto& v = std::invoke(access, t);
      v.clear();
      for (std::size_t i = 0; i < l.size(); ++i) {
        S item{};
        table.read(l.at(i), item);
        v.push_back(std::move(item));
      }
    };
    k.nested = [table, min_items](const T&, nlohmann::ordered_json p) {
      nlohmann::ordered_json a = {{"type", "array"}, {"items", table.schema()}};
      if (min_items) a["minItems"] = min_items;
      a["description"] = p["description"];
      return a;
    };
    return add(std::move(k));
  }

  /// The keys of a member's table, at this level (a section that spreads over several structs).
  template <typename A, typename S>
  ConfigTable& keys_of(A access, const ConfigTable<S>& table) {
    for (const auto& sk : table.keys_) {
      Key k;
      k.name = sk.name;
      k.schema = sk.schema;
      k.unit = sk.unit;
      k.doc = sk.doc;
      k.default_text = sk.default_text;
      k.required = sk.required;
      k.read = [r = sk.read, access](const ConfigNode& s, T& t) { r(s, std::invoke(access, t)); };
      if (sk.value)
        k.value = [v = sk.value, access](const T& t) { return v(std::invoke(access, mut(t))); };
      if (sk.nested)
        k.nested = [f = sk.nested, access](const T& t, nlohmann::ordered_json p) {
          return f(std::invoke(access, mut(t)), std::move(p));
        };
      add(std::move(k));
    }
    for (const auto& c : table.checks_)
      checks_.push_back([c, access](const ConfigNode& s, const T& t) {
        c(s, std::invoke(access, mut(t)));
      });
    return *this;
  }

  /// A key with one valid value (the `type` of a section that has one kind).
  ConfigTable& constant(std::string name, std::string value, std::string doc) {
    Key k = make(std::move(name), "", std::move(doc),
                 {{"type", "string"}, {"enum", nlohmann::ordered_json::array({value})}});
    k.read = [n = k.name, value](const ConfigNode& s, T&) { s.choice(n, value, {value}); };
    k.value = [value](const T&) { return nlohmann::ordered_json(value); };
    return add(std::move(k));
  }

  /// A key read by hand: `read(section, key, out)` is called whether or not the key is present;
  /// `schema` describes it; `value` gives its default as YAML would write it (may be empty).
  ConfigTable& custom(std::string name, nlohmann::ordered_json schema, std::string unit, std::string doc,
                      std::function<void(const ConfigNode&, const std::string&, T&)> read,
                      std::function<nlohmann::ordered_json(const T&)> value = {}) {
    Key k = make(std::move(name), std::move(unit), std::move(doc), std::move(schema));
    k.read = [n = k.name, read](const ConfigNode& s, T& t) { read(s, n, t); };
    k.value = std::move(value);
    return add(std::move(k));
  }

  // ---- modifiers of the last key, and checks.

  /// The last key must be given.
  ConfigTable& required() {
    keys_.back().required = true;
    return *this;
  }
  /// The docs state this default instead of the value in the default T (it comes from elsewhere
  /// in the scenario, e.g. "safety.max_v").
  ConfigTable& default_from(std::string text) {
    keys_.back().default_text = std::move(text);
    return *this;
  }
  /// A check across keys after reading (e.g. max above min); fails with a visnav::Error.
  ConfigTable& check(Check c) {
    checks_.push_back(std::move(c));
    return *this;
  }

 private:
  template <typename>
  friend class ConfigTable;

  struct Key {
    std::string name;
    nlohmann::ordered_json schema;
    std::string unit, doc;
    std::optional<std::string> default_text;
    bool required = false;
    std::function<void(const ConfigNode&, T&)> read;
    std::function<nlohmann::ordered_json(const T&)> value;
    /// Sections: the schema of the nested table (given the key's own, for its description).
    std::function<nlohmann::ordered_json(const T&, nlohmann::ordered_json)> nested;
  };

  static Key make(std::string name, std::string unit, std::string doc, nlohmann::ordered_json schema) {
    Key k;
    k.name = std::move(name);
    k.unit = std::move(unit);
    k.doc = std::move(doc);
    k.schema = std::move(schema);
    return k;
  }
  ConfigTable& add(Key k) {
    keys_.push_back(std::move(k));
    return *this;
  }
  /// Accessors take T&; the schema's defaults are read through them from a const T.
  static T& mut(const T& t) { return const_cast<T&>(t); }
  /// Present and not null (`key: ~` keeps the value, as an absent key does).
  static bool given(const ConfigNode& s, const std::string& key) {
    return s.has(key) && !s.yaml()[key].IsNull();
  }
  static std::string qualified(const ConfigNode& s, const std::string& key) {
    return s.path().empty() ? key : s.path() + "." + key;
  }
  static nlohmann::ordered_json number_schema(double lo, double hi) {
    nlohmann::ordered_json s = {{"type", "number"}};
    if (std::isfinite(lo)) s["minimum"] = lo;
    if (std::isfinite(hi)) s["maximum"] = hi;
    return s;
  }
  template <typename V>
  static void assign(V& v, const std::vector<double>& got) {
    if constexpr (requires { v.resize(got.size()); }) v.resize(got.size());
    for (std::size_t i = 0; i < got.size(); ++i)
      v[i] = static_cast<std::decay_t<decltype(v[0])>>(got[i]);
  }

  std::vector<Key> keys_;
  std::vector<Check> checks_;
};

}  // namespace visnav::core

// Every module uses these: visible as visnav::ConfigTable too (docs/architecture.md, Names).
namespace visnav {
using core::ConfigTable;
using core::config_key_table;
using core::config_default;
}  // namespace visnav
