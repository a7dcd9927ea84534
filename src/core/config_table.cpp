#include "visnav/core/config_table.hpp"

#include <fmt/format.h>

namespace visnav::core {

nlohmann::ordered_json config_default(double v) { return std::isfinite(v) ? nlohmann::ordered_json(v) : nullptr; }

namespace {

std::string cell(const nlohmann::ordered_json& v) {
  if (v.is_string()) return v.get<std::string>();
  return v.dump();
}

std::string type_cell(const nlohmann::ordered_json& p) {
  const std::string type = p.value("type", "");
  if (p.contains("enum")) return "string";
  if (type == "array" && p.contains("items")) {
    const std::string item = p["items"].value("type", "value");
    if (p.contains("minItems") && p.value("minItems", 0) == p.value("maxItems", -1))
      return fmt::format("{} {}s", p["minItems"].get<int>(), item);
    return fmt::format("list of {}s", item.empty() ? "value" : item);
  }
  return type.empty() ? "value" : type;
}

std::string range_cell(const nlohmann::ordered_json& p) {
  if (p.contains("enum")) {
    std::vector<std::string> words;
    for (const auto& w : p["enum"]) words.push_back(fmt::format("`{}`", w.get<std::string>()));
    return fmt::format("{}", fmt::join(words, ", "));
  }
  const nlohmann::ordered_json& b = p.value("type", "") == "array" && p.contains("items") ? p["items"] : p;
  const bool lo = b.contains("minimum"), hi = b.contains("maximum");
  if (lo && hi) return fmt::format("{} .. {}", cell(b["minimum"]), cell(b["maximum"]));
  if (lo) return fmt::format(">= {}", cell(b["minimum"]));
  if (hi) return fmt::format("<= {}", cell(b["maximum"]));
  return "";
}

void rows(const nlohmann::ordered_json& schema, const std::string& prefix, std::string& out) {
  if (!schema.contains("properties")) return;
  for (const auto& [name, p] : schema["properties"].items()) {
    const std::string key = fmt::format("{}{}", prefix, name);
    const bool section = p.value("type", "") == "object" && p.contains("properties");
    const bool list_of_sections = p.value("type", "") == "array" && p.contains("items") &&
                                  p["items"].value("type", "") == "object";
    std::string deflt = p.contains("default")    ? fmt::format("`{}`", cell(p["default"]))
                        : p.contains("x-default") ? p["x-default"].get<std::string>()
                                                  : "";
    const bool required = schema.contains("required") &&
                          std::find(schema["required"].begin(), schema["required"].end(), name) !=
                              schema["required"].end();
    if (required) deflt = "required";
    const std::string doc = p.value("description", "");
    if (section || list_of_sections) {
      out += fmt::format("| `{}` | {} | | | {} | {} |\n", key,
                         section ? "section" : "list of sections", deflt, doc);
      rows(section ? p : p["items"], fmt::format("{}{}", key, section ? "." : "[]."), out);
      continue;
    }
    out += fmt::format("| `{}` | {} | {} | {} | {} | {} |\n", key, type_cell(p), range_cell(p),
                       p.value("x-unit", ""), deflt, doc);
  }
}

}  // namespace

std::string config_key_table(const nlohmann::ordered_json& schema, const std::string& prefix) {
  std::string out = "| key | type | range | unit | default | meaning |\n|---|---|---|---|---|---|\n";
  rows(schema, prefix, out);
  return out;
}

}  // namespace visnav::core
