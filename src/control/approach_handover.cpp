#include "visnav/control/approach_handover.hpp"

#include <cmath>

namespace visnav::control {

ApproachPerception::ApproachPerception(std::unique_ptr<vision::Perception> inner,
                                       std::shared_ptr<HandoverState> state)
    : inner_(std::move(inner)), state_(std::move(state)) {}

vision::Observation ApproachPerception::process(const camera::Frame& frame) {
  vision::Observation obs = inner_->process(frame);
  state_->target_seen = obs.valid;
  if (!state_->handed_over && !obs.valid) {
    obs.valid = true;
    obs.stamp = frame.stamp;
    obs.status = "approach on odometry (" + obs.status + ")";
    obs.points.clear();
    obs.depths.clear();
  }
  return obs;
}

ApproachController::ApproachController(std::unique_ptr<Controller> servo,
                                       std::shared_ptr<HandoverState> state,
                                       const planning::TimedPath& path, Eigen::Vector2d end,
                                       const BacksteppingGains& gains,
                                       const HandoverOptions& options)
    : servo_(std::move(servo)),
      state_(std::move(state)),
      path_(path),
      end_(end),
      gains_(gains),
      options_(options) {}

ControlOutput ApproachController::step(const vision::Observation& obs,
                                       const estimation::Estimate& est, double t) {
  if (state_->handed_over) return servo_->step(obs, est, t);
  if (t0_ < 0) t0_ = t;
  seen_frames_ = state_->target_seen ? seen_frames_ + 1 : 0;
  const double tau = t - t0_;
  const bool ended = tau >= path_.duration();
  const double to_end = (Eigen::Vector2d(est.pose.x, est.pose.y) - end_).norm();
  if (ended && to_end <= options_.tolerance_m && seen_frames_ >= options_.detect_frames) {
    state_->handed_over = true;
    state_->handover_time = t;
    return servo_->step(obs, est, t);
  }
  ControlOutput out;
  if (ended && tau > path_.duration() + options_.timeout_s) {
    out.phase = kApproachTimeoutPhase;
    out.status = Status::kFailed;
    return out;
  }
  const planning::ReferenceState ref = path_.at(tau);
  // Facing away from the path at its start: turn on the spot first, holding the reference.
  const double heading_error = geometry::wrap_angle(ref.pose.theta - est.pose.theta);
  if (ref.s < 0.05 && std::abs(heading_error) > 0.8) {
    t0_ = t;
    out.twist = {0.0, std::copysign(0.6, heading_error)};
    out.phase = kApproachTurnPhase;
    return out;
  }
  const BacksteppingCommand cmd = backstepping_command(est.pose, ref, gains_);
  out.twist = cmd.twist;
  out.phase = kApproachPhase;
  out.diagnostics = {{"e_x", cmd.error.x()},
                     {"e_y", cmd.error.y()},
                     {"e_theta", cmd.error.z()},
                     {"v_ref", ref.v},
                     {"to_end_m", to_end}};
  return out;
}

}  // namespace visnav::control
