#pragma once
// A scenario's simulated run, one step at a time: the system's pipeline, the loop behind its
// faults and safety filter, the recorder and (optionally) the run folder. `run_scenario` is
// `while (sim.observe()) sim.act(); return sim.finish();`; the Python `visnav.Simulation` steps
// it with commands of its own and reads the image, the observation and, kept apart, the truth.
#include <Eigen/Core>
#include <memory>
#include <optional>
#include <vector>

#include "visnav/runtime/pipeline.hpp"
#include "visnav/runtime/run_scenario.hpp"
#include "visnav/runtime/runner.hpp"

namespace visnav::runtime {

class RunOutputs;

/// The loop's options from a scenario's `run:` section (dt, max_time, settle_steps, lost timeout).
RunOptions run_options(const Scenario& scenario);

class Simulation {
 public:
  /// Builds the pipeline (and the run folder when options.write_outputs); visnav::Error on a
  /// scenario its system cannot assemble.
  Simulation(const Scenario& scenario, const RunScenarioOptions& options);
  Simulation(const Simulation&) = delete;
  Simulation& operator=(const Simulation&) = delete;
  ~Simulation();

  /// Begins the next step: grab, perceive, estimate. False once the run has ended.
  bool observe();
  /// What the system's own controller commands for this step's observation (asked once a step;
  /// act() without a command then sends this output). Not the options' controller: the system's.
  const control::ControlOutput& system_output();
  /// Ends the step: `given` (a command from elsewhere, e.g. Python) or the run's controller
  /// output (the options' controller when given, else the system's), through the safety filter.
  void act(const control::ControlOutput* given = nullptr);
  /// The metrics judged on the truth, written to the run folder with the report when it has one.
  /// Once only; the run ends here (a run stopped before its end is "timed out" at its last step).
  RunScenarioResult finish();

  const Scenario& scenario() const { return scenario_; }
  const Pipeline& pipeline() const { return *pipeline_; }
  const LoopStepper& stepper() const { return *stepper_; }
  const RunLog& log() const;
  /// The robot's true pose now (after the last act(): where the next frame is taken).
  geometry::Pose2 true_pose() const;
  /// The true image points of the world's colour targets (each poster's corners TL, TR, BR, BL,
  /// as their perceptions order them) in the true camera at the true pose and time; NaN for a
  /// point behind the camera; empty for a scene without posters.
  std::vector<Eigen::Vector2d> true_image_points() const;

 private:
  Scenario scenario_;
  RunScenarioOptions options_;
  std::unique_ptr<Pipeline> pipeline_;
  std::unique_ptr<control::Controller> controller_;  ///< the options' controller, if any
  std::unique_ptr<RunOutputs> outputs_;
  struct Recorder;
  std::unique_ptr<Recorder> recorder_;
  Loop loop_;
  control::Controller* system_controller_ = nullptr;
  std::unique_ptr<LoopStepper> stepper_;
  std::optional<control::ControlOutput> system_output_;
  bool finished_ = false;
  RunScenarioResult result_;
};

}  // namespace visnav::runtime
