#pragma once
// The loop of DESIGN.md: grab -> perceive -> estimate -> control -> safety -> command -> record,
// and in simulation advance the world by dt. The same loop drives a real robot: only the parts
// plugged into `Loop` differ.
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "visnav/camera/frame.hpp"
#include "visnav/control/controller.hpp"
#include "visnav/estimation/estimate.hpp"
#include "visnav/robot/robot.hpp"
#include "visnav/robot/safety_filter.hpp"
#include "visnav/vision/observation.hpp"

namespace visnav::runtime {

/// One step of the loop as the recorder sees it.
struct StepRecord {
  int step = 0;
  double t = 0.0;
  bool frame_arrived = false;
  std::optional<geometry::Pose2> true_pose;  ///< simulation only
  geometry::Pose2 odometry;
  geometry::Twist2 desired;    ///< controller output
  geometry::Twist2 commanded;  ///< after the safety filter
  bool watchdog = false;
  const camera::Frame* frame = nullptr;  ///< valid during the callback only
  const vision::Observation* observation = nullptr;
  const control::ControlOutput* control = nullptr;
  /// Wall time per stage for this step, milliseconds (name, ms).
  std::vector<std::pair<std::string, double>> stage_ms;
  /// The control thread's CPU time per stage, milliseconds (a worker thread's not counted).
  std::vector<std::pair<std::string, double>> stage_cpu_ms;
};

struct Loop {
  camera::CameraSource* camera = nullptr;
  vision::Perception* perception = nullptr;
  control::Controller* controller = nullptr;
  robot::SafetyFilter* safety = nullptr;
  robot::Robot* robot = nullptr;
  /// Estimation from odometry and observations (default: odometry alone).
  std::function<estimation::Estimate(const vision::Observation&, const geometry::Pose2& odometry)>
      estimate;
  /// Simulation: advance the world by dt (robot motion). Empty for a real robot.
  std::function<void(double dt)> advance;
  /// Simulation: the true robot pose for logs and metrics.
  std::function<geometry::Pose2()> ground_truth;
  /// Called after every step (recording, progress).
  std::function<void(const StepRecord&)> on_step;
  /// Loop time in seconds (a live robot: the wall clock); empty: step * dt (simulation, replays).
  std::function<double()> clock;
  /// Asked when a grab returns no frame: true ends the run (a recording has ended).
  std::function<bool()> stop;
  /// A step whose grab returned no frame trips the watchdog at once (zero command, no ramp): a
  /// live source that waited a control period in vain has stopped (the ROS node). False: the
  /// controller sees no observation and the watchdog waits for its timeout.
  bool brake_without_frame = false;
};

struct RunOptions {
  double dt = 0.05;        ///< control period, seconds
  double max_time = 60.0;  ///< seconds of (simulated) time before timing out
  /// Extra steps with zero command after the controller finishes, so the robot comes to rest.
  int settle_steps = 0;
  /// A lost target stops the robot at once (the controller commands zero); the run ends as lost
  /// only when it stays lost this long, so a single dropped frame does not abort a run.
  double lost_timeout_s = 1.0;
};

struct RunResult {
  control::Status status = control::Status::kRunning;
  std::string reason;  ///< "converged", "timed out", "target lost", "end of frames", ...
  int steps = 0;
  double time = 0.0;
  bool timed_out = false;
  bool interrupted = false;  ///< ended by request_interrupt() (SIGINT, SIGTERM)
};

/// Asks every running loop to stop the robot and end at its next step (status "interrupted").
/// Async-signal-safe: the CLI calls it from its SIGINT / SIGTERM handler.
void request_interrupt();
bool interrupt_requested();
/// Forgets a request (tests; a process that runs again after an interruption).
void clear_interrupt();

/// The loop one step at a time, in two halves, so a caller can look between them (the Python
/// `visnav.Simulation`, a controller written elsewhere): observe() grabs, perceives and estimates;
/// act() controls, filters, commands, records and advances the world. run_loop is
/// `while (s.observe()) s.act(); return s.finish();`, so a stepped run is the run.
class LoopStepper {
 public:
  /// visnav::Error when a part is missing or dt / max_time is not positive.
  LoopStepper(Loop& loop, const RunOptions& options);
  /// The next step's frame, observation and estimate; false once the run has ended (the
  /// controller finished and settled, max_time passed, an interruption, the end of frames).
  bool observe();
  /// Ends the step observe() began: `given` is sent in place of the loop's controller output
  /// (which is then not asked), as if the controller had returned it.
  void act(const control::ControlOutput* given = nullptr);
  /// The run's result (a run that ran out of time is "timed out" and its robot stopped).
  RunResult finish();

  LoopStepper(const LoopStepper&) = delete;
  LoopStepper& operator=(const LoopStepper&) = delete;
  ~LoopStepper();

  bool ended() const;
  /// Index and loop time of the step observe() began.
  int step() const;
  double time() const;
  /// Of the step observe() began (frame: nullptr when none arrived).
  const camera::Frame* frame() const;
  const vision::Observation& observation() const;
  const estimation::Estimate& estimate() const;
  const geometry::Pose2& odometry() const;
  /// True once the controller reported a final status (the loop settles, then ends).
  bool settling() const;
  /// The last act()'s record (commanded twist after the safety filter, watchdog, ...; its frame,
  /// observation and control pointers are not kept).
  const StepRecord& last_record() const;
  /// The result so far (finish() completes it).
  const RunResult& result() const;

 private:
  struct State;
  Loop& loop_;
  RunOptions options_;
  std::unique_ptr<State> st_;
};

/// Runs the loop until the controller reports a final status or max_time passes.
RunResult run_loop(Loop& loop, const RunOptions& options);

}  // namespace visnav::runtime
