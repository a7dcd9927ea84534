#include "visnav/control/feature_change_controller.hpp"

#include <algorithm>
#include <cmath>

#include "visnav/control/ibvs.hpp"
#include "visnav/core/error.hpp"

namespace visnav::control {

void FeatureChangeGains::validate() const {
  require(std::isfinite(k_v) && k_v > 0 && std::isfinite(k_omega) && k_omega > 0,
          "feature-change servo: gains k_v {} and k_omega {} must be > 0", k_v, k_omega);
  require(std::isfinite(max_v) && max_v > 0 && std::isfinite(max_omega) && max_omega > 0,
          "feature-change servo: max_v {} and max_omega {} must be > 0", max_v, max_omega);
}

geometry::Twist2 feature_change_command(const geometry::Pose2& change,
                                        const FeatureChangeGains& g) {
  geometry::Twist2 cmd{g.k_v * change.x, g.k_omega * geometry::wrap_angle(change.theta)};
  double scale = 1.0;
  if (std::abs(cmd.v) > g.max_v) scale = std::min(scale, g.max_v / std::abs(cmd.v));
  if (std::abs(cmd.omega) > g.max_omega) scale = std::min(scale, g.max_omega / std::abs(cmd.omega));
  cmd.v *= scale;
  cmd.omega *= scale;
  return cmd;
}

std::string_view to_string(FeatureChangePhase phase) {
  switch (phase) {
    case FeatureChangePhase::kServo:
      return "servo";
    case FeatureChangePhase::kConverged:
      return "converged";
    case FeatureChangePhase::kStalled:
      return "stalled";
    case FeatureChangePhase::kLost:
      return "lost";
  }
  return "unknown";
}

void FeatureChangeController::Options::validate() const {
  require(regressor != nullptr, "feature-change servo: no regressor");
  require(!desired_pixels.empty(), "feature-change servo: no desired points");
  gains.validate();
  require(std::isfinite(convergence_px) && convergence_px > 0 && convergence_frames >= 1,
          "feature-change servo: convergence_px {} must be > 0 and convergence_frames {} >= 1",
          convergence_px, convergence_frames);
  StallClock::validate(stall_time_s, stall_improvement, "feature-change servo");
}

FeatureChangeController::FeatureChangeController(Options options) : options_(std::move(options)) {
  options_.validate();
}

ControlOutput FeatureChangeController::step(const vision::Observation& obs,
                                            const estimation::Estimate& /*estimate*/, double t) {
  ControlOutput out;
  if (!obs.valid || obs.points.size() != options_.desired_pixels.size()) {
    frames_below_ = 0;
    out.phase = to_string(FeatureChangePhase::kLost);
    out.status = Status::kLost;
    out.diagnostics = {{"feature_error_px", std::nan("")}, {"v_cmd", 0.0}, {"omega_cmd", 0.0}};
    return out;
  }
  const double rms_px = rms_pixel_error(obs.points, options_.desired_pixels);
  const bool stalled =
      stall_.update(rms_px, t, options_.stall_time_s, options_.stall_improvement);
  frames_below_ = rms_px < options_.convergence_px ? frames_below_ + 1 : 0;
  const geometry::Pose2 d = options_.regressor->posture_change(obs.points, options_.desired_pixels);
  geometry::Twist2 cmd = feature_change_command(d, options_.gains);
  if (frames_below_ >= options_.convergence_frames) {
    phase_ = FeatureChangePhase::kConverged;
  } else if (stalled) {
    phase_ = FeatureChangePhase::kStalled;
  } else {
    phase_ = FeatureChangePhase::kServo;
  }
  if (phase_ != FeatureChangePhase::kServo) cmd = {};
  out.twist = cmd;
  out.phase = to_string(phase_);
  out.status = phase_ == FeatureChangePhase::kConverged ? Status::kConverged
               : phase_ == FeatureChangePhase::kStalled ? Status::kFailed
                                                        : Status::kRunning;
  out.diagnostics = {{"feature_error_px", rms_px}, {"pred_dx", d.x}, {"pred_dy", d.y},
                     {"pred_dtheta", d.theta},     {"v_cmd", cmd.v}, {"omega_cmd", cmd.omega}};
  return out;
}

}  // namespace visnav::control
