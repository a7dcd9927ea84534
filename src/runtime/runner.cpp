#include "visnav/runtime/runner.hpp"

#include <atomic>
#include <cmath>
#include <limits>
#include <optional>

#include "visnav/core/error.hpp"
#include "visnav/core/stage_clock.hpp"

namespace visnav::runtime {

namespace {
std::atomic<bool> g_interrupt{false};
static_assert(std::atomic<bool>::is_always_lock_free, "signal handlers need a lock-free flag");
}  // namespace

void request_interrupt() { g_interrupt.store(true, std::memory_order_relaxed); }
bool interrupt_requested() { return g_interrupt.load(std::memory_order_relaxed); }
void clear_interrupt() { g_interrupt.store(false, std::memory_order_relaxed); }

namespace {

/// What the loop carries from one step to the next.
struct LoopState {
  RunResult result;
  double last_fresh = -std::numeric_limits<double>::infinity();  ///< stamp of the last valid obs
  vision::Observation observation;
  int settle_left = -1;  ///< >= 0 once the controller has finished
  double lost_since = std::numeric_limits<double>::quiet_NaN();
};

void check_loop(const Loop& loop, const RunOptions& options) {
  require(loop.camera && loop.perception && loop.controller && loop.safety && loop.robot,
          "run_loop: camera, perception, controller, safety filter and robot are all required");
  require(std::isfinite(options.dt) && options.dt > 0, "run: time step dt must be positive, got {}",
          options.dt);
  require(std::isfinite(options.max_time) && options.max_time > 0,
          "run: max_time must be positive, got {}", options.max_time);
}

/// The observation of this step's frame (invalid without one), its stage times in `rec`.
void perceive(Loop& loop, const std::optional<camera::Frame>& frame, LoopState& st, StepRecord& rec,
              StageClock& clock) {
  if (frame) {
    st.observation = loop.perception->process(*frame);
    if (st.observation.valid) st.last_fresh = st.observation.stamp;
  } else {
    st.observation.valid = false;
    st.observation.status = "no frame";
  }
  // A worker's simulated latency is kept apart: the control thread's own cost is "perceive".
  const double perceive_ms = clock.lap_ms();
  const std::optional<double> wait_ms = loop.perception->last_wait_ms();
  const double waited = frame && wait_ms ? *wait_ms : 0.0;
  rec.stage_ms.emplace_back("perceive", perceive_ms - waited);
  if (wait_ms) rec.stage_ms.emplace_back("perceive_wait", waited);
}

/// The controller's output (zero and "stopped" while settling), filtered and sent to the robot.
control::ControlOutput control_and_command(Loop& loop, const LoopState& st,
                                           const estimation::Estimate& estimate, double t,
                                           StepRecord& rec, StageClock& clock) {
  control::ControlOutput out;
  const bool settling = st.settle_left >= 0;
  if (!settling) {
    out = loop.controller->step(st.observation, estimate, t);
  } else {
    out.phase = "stopped";
    out.status = st.result.status;
  }
  const geometry::Twist2 commanded = loop.safety->filter(settling ? geometry::Twist2{} : out.twist,
                                                         t, settling ? t : st.last_fresh);
  rec.stage_ms.emplace_back("control", clock.lap_ms());
  // A watchdog stop says so in the command stream (the controller's status would not).
  loop.robot->annotate(
      t, out.phase, loop.safety->watchdog_tripped() ? "watchdog" : control::to_string(out.status));
  loop.robot->command(commanded);
  rec.desired = out.twist;
  rec.commanded = commanded;
  rec.watchdog = loop.safety->watchdog_tripped();
  return out;
}

/// A final status ends the run after `settle_steps` more steps (kLost only once the target stayed
/// lost for lost_timeout_s). False when the loop should stop now.
bool update_status(Loop& loop, const RunOptions& options, const control::ControlOutput& out,
                   double t, LoopState& st) {
  bool final_status = out.status != control::Status::kRunning;
  if (out.status == control::Status::kLost) {
    if (std::isnan(st.lost_since)) st.lost_since = t;
    final_status = t - st.lost_since >= options.lost_timeout_s - 1e-9;
  } else {
    st.lost_since = std::numeric_limits<double>::quiet_NaN();
  }
  if (st.settle_left < 0 && final_status) {
    st.result.status = out.status;
    st.result.reason =
        out.status == control::Status::kConverged ? "converged" : st.observation.status;
    if (out.status == control::Status::kFailed && !out.phase.empty())
      st.result.reason = std::string(out.phase);
    loop.robot->stop();
    st.settle_left = options.settle_steps;
  }
  if (st.settle_left == 0) return false;
  if (st.settle_left > 0) --st.settle_left;
  return true;
}

}  // namespace

RunResult run_loop(Loop& loop, const RunOptions& options) {
  check_loop(loop, options);
  LoopState st;
  st.observation.status = "no frame yet";
  const int max_steps = static_cast<int>(std::ceil(options.max_time / options.dt));
  for (int step = 0; loop.clock || step <= max_steps; ++step) {
    const double t = loop.clock ? loop.clock() : step * options.dt;
    if (loop.clock && t > options.max_time) break;
    if (interrupt_requested()) {
      st.result.interrupted = true;
      st.result.reason = "interrupted";
      loop.robot->stop();
      break;
    }
    StepRecord rec;
    rec.step = step;
    rec.t = t;
    StageClock clock;
    const std::optional<camera::Frame> frame = loop.camera->grab();
    rec.stage_ms.emplace_back("grab", clock.lap_ms());
    rec.frame_arrived = frame.has_value();
    if (!frame && loop.stop && loop.stop() && st.settle_left < 0) {
      st.result.reason = "end of frames";
      loop.robot->stop();
      break;
    }
    perceive(loop, frame, st, rec, clock);

    const geometry::Pose2 odom = loop.robot->odometry();
    estimation::Estimate estimate{odom, {}, true};
    if (loop.estimate) estimate = loop.estimate(st.observation, odom);
    rec.stage_ms.emplace_back("estimate", clock.lap_ms());

    const control::ControlOutput out = control_and_command(loop, st, estimate, t, rec, clock);
    rec.true_pose = loop.ground_truth ? std::optional(loop.ground_truth()) : std::nullopt;
    rec.odometry = odom;
    rec.frame = frame ? &*frame : nullptr;
    rec.observation = &st.observation;
    rec.control = &out;
    if (loop.on_step) loop.on_step(rec);

    st.result.steps = step + 1;
    st.result.time = t;
    if (!update_status(loop, options, out, t, st)) break;
    if (loop.advance) loop.advance(options.dt);
  }
  if (st.result.status == control::Status::kRunning && st.result.reason.empty()) {
    st.result.timed_out = true;
    st.result.reason = "timed out";
    loop.robot->stop();
  }
  return st.result;
}

}  // namespace visnav::runtime
