#pragma once
// Subcommands register themselves here (one file per subcommand), so adding a command touches
// only its own file. A command's runner returns the exit code: 0 success, 1 goal not reached,
// 2 bad usage or input (thrown as visnav::Error and printed by main as one line).
#include <CLI/CLI.hpp>
#include <Eigen/Core>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace visnav::cli {

using Runner = std::function<int()>;
/// Adds the subcommand's options to `app` and returns what runs it once parsed.
using CommandFactory = std::function<Runner(CLI::App& app)>;

struct CommandEntry {
  int order;  ///< position in --help
  CommandFactory factory;
};

inline std::vector<CommandEntry>& command_registry() {
  static std::vector<CommandEntry> registry;
  return registry;
}

/// SIGINT and SIGTERM stop the robot and end the run cleanly (status "interrupted", the run
/// folder written whole) instead of killing the process mid-write.
void stop_runs_on_signals();

/// "X,Y" (metres) from option --`what`; anything else is a visnav::Error naming the option.
Eigen::Vector2d parse_point(const std::string& text, const char* what);

inline bool register_command(int order, CommandFactory factory) {
  command_registry().push_back({order, std::move(factory)});
  return true;
}

}  // namespace visnav::cli
