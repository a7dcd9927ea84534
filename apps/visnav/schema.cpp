// `visnav schema [SYSTEM]` prints the JSON Schema of the scenario format (of one system's
// scenarios, or of any system's), for editors that complete and validate YAML against it
// (e.g. `# yaml-language-server: $schema=visnav.schema.json`). `--markdown` prints the key
// reference docs/scenario-keys.md is generated from. Both come from the parser's own tables.
#include <iostream>

#include "command.hpp"
#include "visnav/runtime/scenario.hpp"

namespace visnav::cli {
namespace {

const bool registered = register_command(7, [](CLI::App& app) -> Runner {
  auto system = std::make_shared<std::string>();
  auto markdown = std::make_shared<bool>(false);
  auto* sub = app.add_subcommand("schema", "Print the JSON Schema of scenario files");
  sub->add_option("system", *system, "Only this system's scenarios (default: any system)");
  sub->add_flag("--markdown", *markdown, "Print the key reference (docs/scenario-keys.md)");
  return [system, markdown] {
    if (*markdown)
      std::cout << runtime::scenario_keys_markdown();
    else
      std::cout << runtime::scenario_schema(*system).dump(2) << "\n";
    return 0;
  };
});

}  // namespace
}  // namespace visnav::cli
