// visnav command-line tool: thin; parses arguments, calls the app layer, sets the exit code.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <csignal>
#include <exception>
#include <iostream>

#include "command.hpp"
#include "visnav/core/error.hpp"
#include "visnav/runtime/runner.hpp"

namespace visnav::cli {
namespace {
extern "C" void on_stop_signal(int) { runtime::request_interrupt(); }
}  // namespace

void stop_runs_on_signals() {
  std::signal(SIGINT, on_stop_signal);
  std::signal(SIGTERM, on_stop_signal);
}
}  // namespace visnav::cli

int main(int argc, char** argv) {
  CLI::App app{"visnav: vision-based navigation and visual servoing for differential-drive robots"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "visnav 0.1.0");

  auto& registry = visnav::cli::command_registry();
  std::sort(registry.begin(), registry.end(),
            [](const auto& a, const auto& b) { return a.order < b.order; });
  std::vector<std::pair<CLI::App*, visnav::cli::Runner>> runners;
  for (auto& entry : registry) {
    const std::size_t before = app.get_subcommands({}).size();
    auto runner = entry.factory(app);
    const auto subs = app.get_subcommands({});
    if (subs.size() > before) runners.emplace_back(subs.back(), std::move(runner));
  }

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;  // bad usage is exit code 2, --help is 0
  }
  try {
    for (auto& [sub, runner] : runners)
      if (sub->parsed()) return runner();
  } catch (const visnav::Error& e) {
    std::cerr << "visnav: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "visnav: error: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
