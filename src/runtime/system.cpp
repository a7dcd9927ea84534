#include "visnav/runtime/system.hpp"

#include <algorithm>
#include <map>

#include "visnav/core/error.hpp"

namespace visnav::runtime {

const SystemInfo& find_system(const std::string& name, const std::string& where) {
  const auto& all = systems();
  const auto it =
      std::find_if(all.begin(), all.end(), [&](const SystemInfo& s) { return s.name == name; });
  if (it != all.end()) return *it;
  std::vector<std::string> names;
  for (const auto& s : all) names.push_back(s.name);
  fail("{}system '{}' is not one of: {}", where.empty() ? "" : where + ": ", name,
       fmt::join(names, ", "));
}

nlohmann::json systems_json() {
  std::map<std::string, int> scenarios;  // per system; each built-in is parsed once
  for (const auto& [name, text] : builtin_scenarios()) ++scenarios[load_scenario(name, {}).system];
  nlohmann::json out = nlohmann::json::array();
  for (const auto& s : systems()) {
    out.push_back({{"name", s.name},
                   {"description", s.description},
                   {"docs", s.docs},
                   {"drive", static_cast<bool>(s.drive)},
                   {"builtin_scenarios", scenarios[s.name]}});
  }
  return out;
}

nlohmann::json builtin_scenarios_json() {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& [name, text] : builtin_scenarios()) {
    const Scenario s = load_scenario(name, {});
    out.push_back({{"name", name}, {"system", s.system}, {"description", s.description}});
  }
  return out;
}

}  // namespace visnav::runtime
