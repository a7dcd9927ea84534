// `visnav systems [--json]` lists the registered systems; `visnav scenarios [--json]` the
// built-in scenarios with their system and description.
#include <iostream>
#include <nlohmann/json.hpp>

#include "command.hpp"
#include "visnav/runtime/system.hpp"

namespace visnav::cli {
namespace {

int list_systems(bool json) {
  const nlohmann::json out = runtime::systems_json();
  if (json) {
    std::cout << out.dump(2) << "\n";
    return 0;
  }
  for (const auto& s : out)
    std::cout << fmt::format("{:<18} {}\n{:<18} {} · {} built-in scenario(s){}\n",
                             s["name"].get<std::string>(), s["description"].get<std::string>(), "",
                             s["docs"].get<std::string>(), s["builtin_scenarios"].get<int>(),
                             s["drive"].get<bool>() ? " · visnav drive" : " · simulation only");
  return 0;
}

int list_scenarios(bool json) {
  const nlohmann::json out = runtime::builtin_scenarios_json();
  if (json) {
    std::cout << out.dump(2) << "\n";
    return 0;
  }
  for (const auto& s : out)
    std::cout << fmt::format("{:<36} {:<16} {}\n", s["name"].get<std::string>(),
                             s["system"].get<std::string>(), s["description"].get<std::string>());
  return 0;
}

const bool registered_systems = register_command(5, [](CLI::App& app) -> Runner {
  auto json = std::make_shared<bool>(false);
  auto* sub = app.add_subcommand("systems", "List the systems a scenario can run");
  sub->add_flag("--json", *json, "Print JSON");
  return [json] { return list_systems(*json); };
});

const bool registered_scenarios = register_command(6, [](CLI::App& app) -> Runner {
  auto json = std::make_shared<bool>(false);
  auto* sub = app.add_subcommand("scenarios", "List the built-in scenarios");
  sub->add_flag("--json", *json, "Print JSON");
  return [json] { return list_scenarios(*json); };
});

}  // namespace
}  // namespace visnav::cli
