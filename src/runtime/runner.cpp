#include "visnav/runtime/runner.hpp"

#include <atomic>
#include <cmath>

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

RunResult run_loop(Loop& loop, const RunOptions& options) {
  require(loop.camera && loop.perception && loop.controller && loop.safety && loop.robot,
          "run_loop: camera, perception, controller, safety filter and robot are all required");
  require(std::isfinite(options.dt) && options.dt > 0, "run: time step dt must be positive, got {}",
          options.dt);
  require(std::isfinite(options.max_time) && options.max_time > 0,
          "run: max_time must be positive, got {}", options.max_time);

  RunResult result;
  const int max_steps = static_cast<int>(std::ceil(options.max_time / options.dt));
  double last_fresh = -std::numeric_limits<double>::infinity();
  vision::Observation observation;
  observation.status = "no frame yet";
  int settle_left = -1;  // >= 0 once the controller has finished
  double lost_since = std::numeric_limits<double>::quiet_NaN();

  for (int step = 0; loop.clock || step <= max_steps; ++step) {
    const double t = loop.clock ? loop.clock() : step * options.dt;
    if (loop.clock && t > options.max_time) break;
    if (interrupt_requested()) {
      result.interrupted = true;
      result.reason = "interrupted";
      loop.robot->stop();
      break;
    }
    StepRecord rec;
    rec.step = step;
    rec.t = t;

    StageClock clock;
    std::optional<camera::Frame> frame = loop.camera->grab();
    rec.stage_ms.emplace_back("grab", clock.lap_ms());
    rec.frame_arrived = frame.has_value();
    if (!frame && loop.stop && loop.stop() && settle_left < 0) {
      result.reason = "end of frames";
      loop.robot->stop();
      break;
    }

    if (frame) {
      observation = loop.perception->process(*frame);
      if (observation.valid) last_fresh = observation.stamp;
    } else {
      observation.valid = false;
      observation.status = "no frame";
    }
    {
      // A worker's simulated latency is kept apart: the control thread's own cost is "perceive".
      const double perceive_ms = clock.lap_ms();
      const std::optional<double> wait_ms = loop.perception->last_wait_ms();
      const double waited = frame && wait_ms ? *wait_ms : 0.0;
      rec.stage_ms.emplace_back("perceive", perceive_ms - waited);
      if (wait_ms) rec.stage_ms.emplace_back("perceive_wait", waited);
    }

    const geometry::Pose2 odom = loop.robot->odometry();
    estimation::Estimate estimate{odom, {}, true};
    if (loop.estimate) estimate = loop.estimate(observation, odom);
    rec.stage_ms.emplace_back("estimate", clock.lap_ms());

    control::ControlOutput out;
    if (settle_left < 0) {
      out = loop.controller->step(observation, estimate, t);
    } else {
      out.phase = "stopped";
      out.status = result.status;
    }
    geometry::Twist2 commanded = loop.safety->filter(
        settle_left < 0 ? out.twist : geometry::Twist2{}, t, settle_left < 0 ? last_fresh : t);
    rec.stage_ms.emplace_back("control", clock.lap_ms());
    // A watchdog stop says so in the command stream (the controller's status would not).
    loop.robot->annotate(
        t, out.phase,
        loop.safety->watchdog_tripped() ? "watchdog" : control::to_string(out.status));
    loop.robot->command(commanded);

    rec.true_pose = loop.ground_truth ? std::optional(loop.ground_truth()) : std::nullopt;
    rec.odometry = odom;
    rec.desired = out.twist;
    rec.commanded = commanded;
    rec.watchdog = loop.safety->watchdog_tripped();
    rec.frame = frame ? &*frame : nullptr;
    rec.observation = &observation;
    rec.control = &out;
    if (loop.on_step) loop.on_step(rec);

    result.steps = step + 1;
    result.time = t;
    bool final_status = out.status != control::Status::running;
    if (out.status == control::Status::lost) {
      if (std::isnan(lost_since)) lost_since = t;
      final_status = t - lost_since >= options.lost_timeout_s - 1e-9;
    } else {
      lost_since = std::numeric_limits<double>::quiet_NaN();
    }
    if (settle_left < 0 && final_status) {
      result.status = out.status;
      result.reason = out.status == control::Status::converged ? "converged" : observation.status;
      if (out.status == control::Status::failed && !out.phase.empty())
        result.reason = std::string(out.phase);
      loop.robot->stop();
      settle_left = options.settle_steps;
    }
    if (settle_left == 0) break;
    if (settle_left > 0) --settle_left;
    if (loop.advance) loop.advance(options.dt);
  }
  if (result.status == control::Status::running && result.reason.empty()) {
    result.timed_out = true;
    result.reason = "timed out";
    loop.robot->stop();
  }
  return result;
}

}  // namespace visnav::runtime
