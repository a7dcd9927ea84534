// visnav command-line tool: thin; parses arguments, calls the app layer, sets the exit code.
#include <CLI/CLI.hpp>
#include <iostream>

int main(int argc, char** argv) {
  CLI::App app{"visnav: vision-based navigation and visual servoing for differential-drive robots"};
  app.require_subcommand(1);
  CLI11_PARSE(app, argc, argv);
  return 0;
}
