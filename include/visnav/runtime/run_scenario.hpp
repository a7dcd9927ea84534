#pragma once
// Runs a scenario end to end in simulation and writes its run folder.
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "visnav/control/controller.hpp"
#include "visnav/runtime/scenario.hpp"

namespace visnav::runtime {

class Pipeline;

/// A controller to run in place of the system's (a Python callable, a user's law), made for
/// each run from its scenario and assembled pipeline (camera model, desired points).
using ControllerFactory =
    std::function<std::unique_ptr<control::Controller>(const Scenario&, const Pipeline&)>;

struct StepRecord;

struct RunScenarioOptions {
  using StepHook = std::function<void(const Pipeline&, const StepRecord&)>;
  std::string out_dir;  ///< run folder; empty: runs/<scenario>-<time>/
  std::string runs_base = "runs";
  bool write_outputs = true;  ///< false: metrics only (tests, benchmarks)
  /// Progress callback (fraction of max_time done, short status), may be empty.
  std::function<void(double, const std::string&)> progress;
  /// Empty: the system's own controller. The run is judged on the truth all the same.
  ControllerFactory controller;
  /// Called after every step with the step's record (its frame, observation, command, truth):
  /// `visnav run --bag` records the run with it.
  StepHook on_step;
};

struct RunScenarioResult {
  nlohmann::json metrics;
  std::string run_folder;  ///< empty when nothing was written
  std::string report;      ///< path of report.html
  bool success = false;
};

RunScenarioResult run_scenario(const Scenario& scenario, const RunScenarioOptions& options);

}  // namespace visnav::runtime
