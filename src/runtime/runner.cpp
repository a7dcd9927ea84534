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

/// Ends the stage `name` of this step: its wall time (less `waited_ms`, a simulated wait that
/// costs no work) and its thread CPU time.
void end_stage(StepRecord& rec, const char* name, StageClock& clock, double waited_ms = 0.0) {
  rec.stage_ms.emplace_back(name, clock.lap_ms() - waited_ms);
  rec.stage_cpu_ms.emplace_back(name, clock.lap_cpu_ms());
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
  const std::optional<double> wait_ms = loop.perception->last_wait_ms();
  const double waited = frame && wait_ms ? *wait_ms : 0.0;
  end_stage(rec, "perceive", clock, waited);
  if (wait_ms) rec.stage_ms.emplace_back("perceive_wait", waited);
}

/// The controller's output (or `given`; zero and "stopped" while settling), filtered and sent
/// to the robot.
control::ControlOutput control_and_command(Loop& loop, const LoopState& st,
                                           const estimation::Estimate& estimate, double t,
                                           StepRecord& rec, StageClock& clock,
                                           const control::ControlOutput* given) {
  control::ControlOutput out;
  const bool settling = st.settle_left >= 0;
  if (!settling) {
    out = given ? *given : loop.controller->step(st.observation, estimate, t);
  } else {
    out.phase = "stopped";
    out.status = st.result.status;
  }
  const bool blind = loop.brake_without_frame && !rec.frame_arrived;
  const double fresh = settling ? t
                       : blind  ? -std::numeric_limits<double>::infinity()
                                : st.last_fresh;
  const geometry::Twist2 commanded =
      loop.safety->filter(settling ? geometry::Twist2{} : out.twist, t, fresh);
  end_stage(rec, "control", clock);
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

struct LoopStepper::State {
  LoopState loop;
  int step = 0;
  int max_steps = 0;
  double t = 0.0;
  bool ended = false;
  bool observed = false;  ///< observe() began a step that act() has not ended
  std::optional<camera::Frame> frame;
  geometry::Pose2 odometry;
  estimation::Estimate estimate;
  StepRecord rec;   ///< of the step observe() began
  StepRecord last;  ///< of the last step act() ended (without its pointers)
  StageClock clock;
};

LoopStepper::LoopStepper(Loop& loop, const RunOptions& options)
    : loop_(loop), options_(options), st_(std::make_unique<State>()) {
  check_loop(loop, options);
  st_->loop.observation.status = "no frame yet";
  st_->max_steps = static_cast<int>(std::ceil(options.max_time / options.dt));
}

LoopStepper::~LoopStepper() = default;

bool LoopStepper::observe() {
  State& s = *st_;
  LoopState& st = s.loop;
  require(!s.observed, "LoopStepper: observe() called twice without act()");
  if (s.ended) return false;
  if (!loop_.clock && s.step > s.max_steps) return !(s.ended = true);
  s.t = loop_.clock ? loop_.clock() : s.step * options_.dt;
  if (loop_.clock && s.t > options_.max_time) return !(s.ended = true);
  if (interrupt_requested()) {
    st.result.interrupted = true;
    st.result.reason = "interrupted";
    loop_.robot->stop();
    return !(s.ended = true);
  }
  s.rec = StepRecord{};
  s.rec.step = s.step;
  s.rec.t = s.t;
  s.clock.restart();
  s.frame = loop_.camera->grab();
  end_stage(s.rec, "grab", s.clock);
  s.rec.frame_arrived = s.frame.has_value();
  if (!s.frame && loop_.stop && loop_.stop() && st.settle_left < 0) {
    st.result.reason = "end of frames";
    loop_.robot->stop();
    return !(s.ended = true);
  }
  perceive(loop_, s.frame, st, s.rec, s.clock);
  s.odometry = loop_.robot->odometry();
  if (loop_.estimate) {
    s.estimate = loop_.estimate(st.observation, s.odometry);
  } else {
    s.estimate = estimation::Estimate{};
    s.estimate.pose = s.odometry;
    s.estimate.valid = true;
  }
  end_stage(s.rec, "estimate", s.clock);
  s.observed = true;
  return true;
}

void LoopStepper::act(const control::ControlOutput* given) {
  State& s = *st_;
  LoopState& st = s.loop;
  require(s.observed, "LoopStepper: act() called without observe()");
  s.observed = false;
  // Time spent by the caller between the halves is not the loop's.
  s.clock.restart();
  const control::ControlOutput out =
      control_and_command(loop_, st, s.estimate, s.t, s.rec, s.clock, given);
  s.rec.true_pose = loop_.ground_truth ? std::optional(loop_.ground_truth()) : std::nullopt;
  s.rec.odometry = s.odometry;
  s.rec.frame = s.frame ? &*s.frame : nullptr;
  s.rec.observation = &st.observation;
  s.rec.control = &out;
  if (loop_.on_step) loop_.on_step(s.rec);
  s.last = s.rec;
  s.last.frame = nullptr;
  s.last.observation = nullptr;
  s.last.control = nullptr;

  st.result.steps = s.step + 1;
  st.result.time = s.t;
  if (!update_status(loop_, options_, out, s.t, st)) {
    s.ended = true;
    return;
  }
  if (loop_.advance) loop_.advance(options_.dt);
  ++s.step;
}

RunResult LoopStepper::finish() {
  LoopState& st = st_->loop;
  st_->ended = true;
  if (st.result.status == control::Status::kRunning && st.result.reason.empty()) {
    st.result.timed_out = true;
    st.result.reason = "timed out";
    loop_.robot->stop();
  }
  return st.result;
}

bool LoopStepper::ended() const { return st_->ended; }
int LoopStepper::step() const { return st_->step; }
double LoopStepper::time() const { return st_->t; }
const camera::Frame* LoopStepper::frame() const { return st_->frame ? &*st_->frame : nullptr; }
const vision::Observation& LoopStepper::observation() const { return st_->loop.observation; }
const estimation::Estimate& LoopStepper::estimate() const { return st_->estimate; }
const geometry::Pose2& LoopStepper::odometry() const { return st_->odometry; }
bool LoopStepper::settling() const { return st_->loop.settle_left >= 0; }
const StepRecord& LoopStepper::last_record() const { return st_->last; }
const RunResult& LoopStepper::result() const { return st_->loop.result; }

RunResult run_loop(Loop& loop, const RunOptions& options) {
  LoopStepper stepper(loop, options);
  while (stepper.observe()) stepper.act();
  return stepper.finish();
}

}  // namespace visnav::runtime
