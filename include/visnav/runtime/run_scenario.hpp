#pragma once
// Runs a scenario end to end in simulation and writes its run folder.
#include <functional>
#include <nlohmann/json.hpp>
#include <string>

#include "visnav/runtime/scenario.hpp"

namespace visnav::runtime {

struct RunScenarioOptions {
  std::string out_dir;  ///< run folder; empty: runs/<scenario>-<time>/
  std::string runs_base = "runs";
  bool write_outputs = true;  ///< false: metrics only (tests, benchmarks)
  /// Progress callback (fraction of max_time done, short status), may be empty.
  std::function<void(double, const std::string&)> progress;
};

struct RunScenarioResult {
  nlohmann::json metrics;
  std::string run_folder;  ///< empty when nothing was written
  std::string report;      ///< path of report.html
  bool success = false;
};

RunScenarioResult run_scenario(const Scenario& scenario, const RunScenarioOptions& options);

}  // namespace visnav::runtime
