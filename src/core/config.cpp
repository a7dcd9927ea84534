#include "visnav/core/config.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace visnav::core {

std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

std::string nearest_word(std::string_view word, const std::vector<std::string>& candidates) {
  std::string best;
  std::size_t best_d = std::numeric_limits<std::size_t>::max();
  for (const auto& c : candidates) {
    const std::size_t d = edit_distance(word, c);
    if (d < best_d) {
      best_d = d;
      best = c;
    }
  }
  // Only suggest something plausibly meant: at most half the word changed.
  if (best_d > std::max<std::size_t>(2, word.size() / 2)) return {};
  return best;
}

ConfigNode ConfigNode::load_file(const std::string& file) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::exists(file, ec)) fail("{}: no such file", file);
  if (fs::is_directory(file, ec)) fail("{}: is a directory, expected a YAML file", file);
  std::ifstream in(file);
  if (!in) fail("{}: cannot be read", file);
  std::stringstream ss;
  ss << in.rdbuf();
  return load_string(ss.str(), file);
}

ConfigNode ConfigNode::load_string(const std::string& text, const std::string& name) {
  try {
    YAML::Node root = YAML::Load(text);
    if (!root.IsMap() && !root.IsNull())
      fail("{}: expected a YAML map at the top level", name);
    if (root.IsNull()) root = YAML::Node(YAML::NodeType::Map);
    return ConfigNode(root, name, "");
  } catch (const YAML::ParserException& e) {
    fail("{}:{}: malformed YAML: {}", name, e.mark.line + 1, e.msg);
  }
}

void ConfigNode::apply_override(const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    fail("--set '{}': expected key=value (for example robot.wheel_radius=0.09)", assignment);
  const std::string key = assignment.substr(0, eq);
  const std::string text = assignment.substr(eq + 1);
  YAML::Node value;
  try {
    value = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    fail("--set '{}': malformed value: {}", assignment, e.msg);
  }
  std::vector<std::string> parts;
  std::stringstream ss(key);
  for (std::string p; std::getline(ss, p, '.');) {
    if (p.empty()) fail("--set '{}': empty key component", assignment);
    parts.push_back(p);
  }
  // yaml-cpp nodes are handles: walk and assign in place.
  std::vector<YAML::Node> chain{node_};
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    YAML::Node next = chain.back()[parts[i]];
    if (!next.IsDefined() || next.IsNull()) {
      chain.back()[parts[i]] = YAML::Node(YAML::NodeType::Map);
      next = chain.back()[parts[i]];
    } else if (!next.IsMap()) {
      fail("--set '{}': '{}' is not a section", assignment, parts[i]);
    }
    chain.push_back(next);
  }
  chain.back()[parts.back()] = value;
}

std::string ConfigNode::where() const {
  const auto mark = node_.Mark();
  if (mark.line >= 0 && node_.IsDefined()) return fmt::format("{}:{}", file_, mark.line + 1);
  return file_;
}

std::string ConfigNode::where(const std::string& key) const {
  if (has(key)) {
    const auto mark = node_[key].Mark();
    if (mark.line >= 0) return fmt::format("{}:{}", file_, mark.line + 1);
  }
  return where();
}

ConfigNode ConfigNode::child(const std::string& key) const {
  // A missing key is a valid null node, not yaml-cpp's "zombie" one: assigning a zombie (e.g. a
  // scenario without a perception: section) throws YAML::InvalidNode (found by fuzz_scenario).
  YAML::Node n = node_.IsMap() && node_[key].IsDefined() ? node_[key] : YAML::Node();
  return ConfigNode(n, file_, qualified(key));
}

ConfigNode ConfigNode::at(std::size_t i) const {
  return ConfigNode(node_[i], file_, fmt::format("{}[{}]", path_, i));
}

std::string ConfigNode::key_name(const YAML::Node& key) const {
  // A key that is a list or a map ({[a]: 1}) has no name; as<std::string>() would throw
  // YAML::TypedBadConversion (found by fuzz_scenario).
  if (!key.IsScalar()) {
    const auto mark = key.Mark();
    fail("{}: '{}' has a key that is not a plain name",
         mark.line >= 0 ? fmt::format("{}:{}", file_, mark.line + 1) : file_,
         path_.empty() ? "<root>" : path_);
  }
  return key.Scalar();
}

std::vector<std::string> ConfigNode::keys() const {
  std::vector<std::string> out;
  if (!node_.IsMap()) return out;
  for (const auto& kv : node_) out.push_back(key_name(kv.first));
  return out;
}

void ConfigNode::check_keys(std::initializer_list<std::string_view> allowed) const {
  check_keys(std::vector<std::string>(allowed.begin(), allowed.end()));
}

void ConfigNode::check_keys(const std::vector<std::string>& allowed) const {
  if (!defined()) return;
  if (!node_.IsMap())
    fail("{}: '{}' must be a map of keys", where(), path_.empty() ? "<root>" : path_);
  for (const auto& kv : node_) {
    const std::string key = key_name(kv.first);
    if (std::find(allowed.begin(), allowed.end(), key) != allowed.end()) continue;
    const auto mark = kv.first.Mark();
    const std::string at = mark.line >= 0 ? fmt::format("{}:{}", file_, mark.line + 1) : file_;
    const std::string near = nearest_word(key, allowed);
    if (near.empty())
      fail("{}: unknown key '{}' (valid keys: {})", at, qualified(key), fmt::join(allowed, ", "));
    fail("{}: unknown key '{}' (did you mean '{}'?)", at, qualified(key), near);
  }
}

double ConfigNode::number(const std::string& key, double fallback, double lo, double hi) const {
  const double v = get<double>(key, fallback);
  if (v < lo || v > hi)
    fail("{}: '{}' = {} is out of range [{}, {}]", where(key), qualified(key), v, lo, hi);
  return v;
}

int ConfigNode::integer(const std::string& key, int fallback, int lo, int hi) const {
  const int v = get<int>(key, fallback);
  if (v < lo || v > hi)
    fail("{}: '{}' = {} is out of range [{}, {}]", where(key), qualified(key), v, lo, hi);
  return v;
}

std::string ConfigNode::choice(const std::string& key, const std::string& fallback,
                               std::initializer_list<std::string_view> choices) const {
  const std::string v = get<std::string>(key, fallback);
  for (auto c : choices)
    if (v == c) return v;
  fail("{}: '{}' = '{}' is not one of: {}", where(key), qualified(key), v, fmt::join(choices, ", "));
}

std::vector<double> ConfigNode::numbers(const std::string& key, std::vector<double> fallback,
                                        std::size_t expected_size) const {
  if (!has(key)) return fallback;
  const YAML::Node n = node_[key];
  if (!n.IsSequence() || n.size() != expected_size)
    fail("{}: '{}' must be a list of {} numbers", where(key), qualified(key), expected_size);
  std::vector<double> out;
  for (std::size_t i = 0; i < n.size(); ++i) out.push_back(as<double>(n[i], key));
  return out;
}

}  // namespace visnav::core
