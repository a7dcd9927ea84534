#include "visnav/robot/safety_filter.hpp"

#include <algorithm>
#include <cmath>

#include "visnav/core/error.hpp"

namespace visnav::robot {

void SafetyFilter::Options::validate() const {
  auto positive = [](double x) { return std::isfinite(x) && x > 0.0; };
  require(positive(max_v), "safety max_v = {} m/s must be finite and positive", max_v);
  require(positive(max_omega), "safety max_omega = {} rad/s must be finite and positive",
          max_omega);
  require(positive(max_accel_v), "safety max_accel_v = {} m/s^2 must be finite and positive",
          max_accel_v);
  require(positive(max_accel_omega),
          "safety max_accel_omega = {} rad/s^2 must be finite and positive", max_accel_omega);
  require(positive(watchdog_timeout_s),
          "safety watchdog_timeout_s = {} s must be finite and positive", watchdog_timeout_s);
  drive.validate();
}

SafetyFilter::SafetyFilter(Options options) : options_(options) { options_.validate(); }

void SafetyFilter::reset() {
  previous_ = {};
  previous_time_ = 0.0;
  has_previous_time_ = false;
  tripped_ = false;
}

geometry::Twist2 SafetyFilter::saturate(const geometry::Twist2& d) const {
  if (!std::isfinite(d.v) || !std::isfinite(d.omega)) return {};
  // One common factor keeps omega / v (the path curvature) unchanged.
  double s = 1.0;
  if (std::abs(d.v) > options_.max_v) s = std::min(s, options_.max_v / std::abs(d.v));
  if (std::abs(d.omega) > options_.max_omega)
    s = std::min(s, options_.max_omega / std::abs(d.omega));
  geometry::Twist2 t{d.v * s, d.omega * s};
  const WheelSpeeds w = to_wheel_speeds(t, options_.drive);
  const WheelSpeeds ws = saturate_wheels(w, options_.drive.max_wheel_speed);
  if (ws.left != w.left || ws.right != w.right) t = to_twist(ws, options_.drive);
  return t;
}

geometry::Twist2 SafetyFilter::filter(const geometry::Twist2& desired, double now,
                                      double last_fresh_observation_stamp) {
  const bool stale = !std::isfinite(now) || !std::isfinite(last_fresh_observation_stamp) ||
                     now - last_fresh_observation_stamp > options_.watchdog_timeout_s;
  double dt = 0.0;
  if (std::isfinite(now)) {
    if (has_previous_time_) dt = now - previous_time_;
    previous_time_ = now;
    has_previous_time_ = true;
  }
  tripped_ = stale;
  if (stale) {
    previous_ = {};  // brake now, see the header
    return previous_;
  }

  const geometry::Twist2 target = saturate(desired);
  geometry::Twist2 out = previous_;
  if (std::isfinite(dt) && dt > 0.0) {
    // Move along the straight line from the previous output to the target, as far as the
    // tightest of the v, omega and wheel acceleration limits allows. Both end points satisfy the
    // (convex) velocity and wheel-speed limits, so every point between them does too.
    const double dv = target.v - previous_.v, dw = target.omega - previous_.omega;
    const WheelSpeeds dwheel = to_wheel_speeds({dv, dw}, options_.drive);
    double s = 1.0;
    if (std::abs(dv) > options_.max_accel_v * dt)
      s = std::min(s, options_.max_accel_v * dt / std::abs(dv));
    if (std::abs(dw) > options_.max_accel_omega * dt)
      s = std::min(s, options_.max_accel_omega * dt / std::abs(dw));
    const double dwheel_max = std::max(std::abs(dwheel.left), std::abs(dwheel.right));
    if (dwheel_max > options_.drive.max_wheel_accel * dt)
      s = std::min(s, options_.drive.max_wheel_accel * dt / dwheel_max);
    out = s == 1.0 ? target : geometry::Twist2{previous_.v + s * dv, previous_.omega + s * dw};
  }
  // Rounding guard: the interpolation may land an ulp outside the limits.
  out.v = std::clamp(out.v, -options_.max_v, options_.max_v);
  out.omega = std::clamp(out.omega, -options_.max_omega, options_.max_omega);
  const WheelSpeeds w = to_wheel_speeds(out, options_.drive);
  const double m = std::max(std::abs(w.left), std::abs(w.right));
  if (m > options_.drive.max_wheel_speed) {
    const double k = options_.drive.max_wheel_speed / m * (1.0 - 1e-15);
    out.v *= k;
    out.omega *= k;
  }
  previous_ = out;
  return out;
}

}  // namespace visnav::robot
