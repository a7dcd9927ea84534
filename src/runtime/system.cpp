#include "visnav/runtime/system.hpp"

#include <algorithm>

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

}  // namespace visnav::runtime
