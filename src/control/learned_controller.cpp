#include "visnav/control/learned_controller.hpp"

#include <algorithm>
#include <cmath>

#include "visnav/control/ibvs.hpp"
#include "visnav/core/error.hpp"

namespace visnav::control {

void PostureGains::validate() const {
  auto positive = [](double x) { return std::isfinite(x) && x > 0; };
  require(positive(k_v) && positive(k_heading) && positive(lookahead) &&
              positive(min_lookahead_m) && positive(reverse_v) && positive(max_heading_deg) &&
              max_heading_deg <= 90,
          "posture law: k_v, k_heading, lookahead, min_lookahead_m must be > 0 and "
          "max_heading_deg in (0, 90]");
  require(
      std::isfinite(min_v) && min_v >= 0 && std::isfinite(final_radius_m) && final_radius_m >= 0,
      "posture law: min_v and final_radius_m must be >= 0");
}

geometry::Twist2 posture_law(const geometry::Pose2& d, const PostureGains& g,
                             const HeadingWindow* view) {
  if (std::hypot(d.x, d.y) < g.final_radius_m) return {0.0, g.k_heading * d.theta};
  // The robot in the goal frame: ex < 0 behind the goal, ey to its left, et its heading.
  const geometry::Pose2 r = d.inverse();
  const double remaining = -r.x;
  const double ahead = std::max(g.min_lookahead_m, g.lookahead * std::abs(remaining));
  const double carrot_x = std::min(r.x + ahead, 0.0);
  const double max_h = geometry::deg2rad(g.max_heading_deg);
  double heading = std::atan2(-r.y, std::max(carrot_x - r.x, 1e-3));
  if (remaining < 0) heading = std::atan2(r.y, std::max(r.x - carrot_x, 1e-3));  // reversing
  heading = std::clamp(heading, -max_h, max_h);
  if (view) heading = std::clamp(heading, view->lo, view->hi);
  double v = g.k_v * remaining * std::cos(r.theta);
  if (std::abs(v) < g.min_v) v = std::copysign(g.min_v, remaining);
  return {v, g.k_heading * geometry::wrap_angle(heading - r.theta)};
}

std::string_view to_string(LearnedPhase phase) {
  switch (phase) {
    case LearnedPhase::kAlign:
      return "align";
    case LearnedPhase::kServo:
      return "servo";
    case LearnedPhase::kTurn:
      return "turn";
    case LearnedPhase::kConverged:
      return "converged";
    case LearnedPhase::kLost:
      return "lost";
  }
  return "unknown";
}

void LearnedController::Options::validate() const {
  require(regressor != nullptr, "learned controller: no regressor");
  require(!desired_pixels.empty(), "learned controller: no desired pixels");
  require(std::isfinite(align_tol_deg) && align_tol_deg > 0,
          "learned controller: align_tol_deg must be > 0, got {}", align_tol_deg);
  require(std::isfinite(align_gain) && align_gain > 0,
          "learned controller: align_gain must be > 0, got {}", align_gain);
  gains.validate();
  require(std::isfinite(position_tol_m) && position_tol_m > 0,
          "learned controller: position_tol_m must be > 0, got {}", position_tol_m);
  require(std::isfinite(heading_tol_deg) && heading_tol_deg > 0,
          "learned controller: heading_tol_deg must be > 0, got {}", heading_tol_deg);
  require(convergence_frames >= 1, "learned controller: convergence_frames must be >= 1");
  require(std::isfinite(max_v) && max_v >= 0 && std::isfinite(max_omega) && max_omega >= 0,
          "learned controller: max_v and max_omega must be >= 0");
  require(image_width_px == 0 || (std::isfinite(focal_px) && focal_px > 0 &&
                                  std::isfinite(principal_px) && principal_px > 0 &&
                                  principal_px < image_width_px &&
                                  std::isfinite(border_margin_px) && border_margin_px >= 0 &&
                                  2 * border_margin_px < image_width_px &&
                                  std::isfinite(border_gain) && border_gain >= 0),
          "learned controller: the visibility guard needs focal_px > 0, principal_px in the "
          "image, a border margin below half the image width and border_gain >= 0");
}

namespace {

/// The visibility guard of LearnedController::Options on a command.
geometry::Twist2 keep_in_view(geometry::Twist2 cmd, const std::vector<Eigen::Vector2d>& pixels,
                              const LearnedController::Options& o) {
  if (o.image_width_px <= 0 || pixels.empty()) return cmd;
  double u_min = pixels.front().x(), u_max = u_min;
  for (const auto& p : pixels) {
    u_min = std::min(u_min, p.x());
    u_max = std::max(u_max, p.x());
  }
  const double left = o.border_margin_px - u_min;  // > 0: inside the left margin
  const double right = u_max - (o.image_width_px - 1 - o.border_margin_px);
  if (left > 0 && right > 0) return {-o.gains.reverse_v, 0.0};
  // Turning left (omega > 0) moves the image to the right.
  if (left > 0) cmd.omega = std::max({cmd.omega, 0.0, o.border_gain * left / o.focal_px});
  if (right > 0) cmd.omega = std::min({cmd.omega, 0.0, -o.border_gain * right / o.focal_px});
  return cmd;
}

/// The relative turns [lo, hi] (rad, positive = left) after which every point is still outside
/// the guard's margins: turning left by a moves a point's bearing atan((u - cx) / f) by about a
/// (the camera's 0.1 m lever is left to the margin). Empty guard or no points: unbounded.
HeadingWindow view_turns(const std::vector<Eigen::Vector2d>& pixels,
                         const LearnedController::Options& o) {
  HeadingWindow w{-M_PI, M_PI};
  if (o.image_width_px <= 0 || !o.view_window || pixels.empty()) return w;
  auto bearing = [&](double u) { return std::atan((u - o.principal_px) / o.focal_px); };
  double b_min = bearing(pixels.front().x()), b_max = b_min;
  for (const auto& p : pixels) {
    b_min = std::min(b_min, bearing(p.x()));
    b_max = std::max(b_max, bearing(p.x()));
  }
  w.lo = bearing(o.border_margin_px) - b_min;
  w.hi = bearing(o.image_width_px - 1 - o.border_margin_px) - b_max;
  if (w.lo > w.hi) w.lo = w.hi = 0.5 * (w.lo + w.hi);  // wider than the window: centre it
  return w;
}

}  // namespace

LearnedController::LearnedController(Options options) : options_(std::move(options)) {
  options_.validate();
  phase_ = options_.align_first ? LearnedPhase::kAlign : LearnedPhase::kServo;
}

ControlOutput LearnedController::step(const vision::Observation& obs,
                                      const estimation::Estimate& /*estimate*/, double /*t*/) {
  ControlOutput out;
  const auto* m = obs.payload_as<LearnedServoObservation>();
  if (!obs.valid || !m || m->pixels.size() != options_.desired_pixels.size()) {
    frames_below_ = 0;
    out.phase = to_string(LearnedPhase::kLost);
    out.status = Status::kLost;
    out.diagnostics = {{"feature_error_px", std::nan("")}, {"v_cmd", 0.0}, {"omega_cmd", 0.0}};
    return out;
  }
  const double rms_px = rms_pixel_error(m->pixels, options_.desired_pixels);
  const geometry::Pose2 d = options_.regressor->goal_in_robot(m->pixels);

  geometry::Twist2 cmd;
  const HeadingWindow turns = view_turns(m->pixels, options_);
  if (phase_ == LearnedPhase::kAlign) {
    // Rotation first: turn on the spot until the epipolar rotation to the goal view is removed,
    // or as far towards it as the view allows (a start facing the target off the goal's line
    // cannot take the goal's heading without losing a square).
    const double turn = std::clamp(-m->rotation, turns.lo, turns.hi);
    if (m->rotation_ok && std::abs(turn) > geometry::deg2rad(options_.align_tol_deg))
      cmd.omega = options_.align_gain * turn;
    else
      phase_ = LearnedPhase::kServo;
  }
  if (phase_ != LearnedPhase::kAlign) {
    // Near the goal only the heading is corrected; the hysteresis (2x) keeps the network's
    // residual error from switching the robot between driving and turning.
    const double rho = std::hypot(d.x, d.y);
    if (rho < options_.position_tol_m) near_ = true;
    if (rho > 2.0 * options_.position_tol_m) near_ = false;
    const bool inside = near_ && std::abs(d.theta) < geometry::deg2rad(options_.heading_tol_deg);
    frames_below_ = inside ? frames_below_ + 1 : 0;
    phase_ = frames_below_ >= options_.convergence_frames ? LearnedPhase::kConverged
             : near_                                      ? LearnedPhase::kTurn
                                                          : LearnedPhase::kServo;
    if (phase_ == LearnedPhase::kServo) {
      // Too close to the goal to remove the lateral error within the heading limit: back up
      // along the line (steering so that reversing reduces the offset), then approach again.
      const geometry::Pose2 r = d.inverse();
      const HeadingWindow view{r.theta + turns.lo, r.theta + turns.hi};
      const double ey = std::abs(r.y), remaining = -r.x;
      if (ey > options_.position_tol_m && remaining < 1.5 * ey) reversing_ = true;
      // Far enough back that one approach removes most of the offset (3x: up to 5 approaches
      // near the goal, where the view allows only ~10 deg; 6x: 30 % less time on 7 starts).
      if (remaining > 6.0 * ey + 0.1) reversing_ = false;
      if (reversing_) {
        const double max_h = geometry::deg2rad(options_.gains.max_heading_deg);
        const double heading =
            std::clamp(std::clamp(std::atan2(r.y, 0.3), -max_h, max_h), view.lo, view.hi);
        cmd = {-options_.gains.reverse_v,
               options_.gains.k_heading * geometry::wrap_angle(heading - r.theta)};
      } else {
        cmd = posture_law(d, options_.gains, &view);
      }
    }
    if (phase_ == LearnedPhase::kTurn) cmd.omega = options_.gains.k_heading * d.theta;
  }
  cmd = keep_in_view(cmd, m->pixels, options_);
  double scale = 1.0;
  if (options_.max_v > 0 && std::abs(cmd.v) > options_.max_v)
    scale = std::min(scale, options_.max_v / std::abs(cmd.v));
  if (options_.max_omega > 0 && std::abs(cmd.omega) > options_.max_omega)
    scale = std::min(scale, options_.max_omega / std::abs(cmd.omega));
  cmd.v *= scale;
  cmd.omega *= scale;

  out.twist = cmd;
  out.phase = to_string(phase_);
  out.status = phase_ == LearnedPhase::kConverged ? Status::kConverged : Status::kRunning;
  out.diagnostics = {{"feature_error_px", rms_px},
                     {"pred_dx", d.x},
                     {"pred_dy", d.y},
                     {"pred_dtheta", d.theta},
                     {"epipolar_rotation", m->rotation_ok ? m->rotation : std::nan("")},
                     {"v_cmd", cmd.v},
                     {"omega_cmd", cmd.omega}};
  return out;
}

}  // namespace visnav::control
