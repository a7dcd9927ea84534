#pragma once
// Last stage before the robot: whatever a controller asks for, the command that leaves here is
// finite and within the velocity, wheel-speed and acceleration limits, and it is zero when the
// perception has gone stale (watchdog).
#include "visnav/geometry/pose2.hpp"
#include "visnav/robot/diff_drive.hpp"

namespace visnav::robot {

class SafetyFilter {
 public:
  struct Options {
    double max_v = 0.5;               ///< m/s, |v| limit
    double max_omega = 1.5;           ///< rad/s, |omega| limit
    double max_accel_v = 1.0;         ///< m/s^2
    double max_accel_omega = 3.0;     ///< rad/s^2
    double watchdog_timeout_s = 0.5;  ///< zero command when the last fresh observation is older
    DiffDriveParams drive;            ///< wheel speed and wheel acceleration limits
    /// Throws visnav::Error unless every limit is finite and positive.
    void validate() const;
  };

  explicit SafetyFilter(Options options);

  /// Filters one command at time `now` (s). `last_fresh_observation_stamp` is the time of the
  /// newest observation the command is based on (NaN when there has never been one).
  ///  1. a non-finite desired v or omega becomes zero;
  ///  2. v and omega are scaled together to |v| <= max_v, |omega| <= max_omega (keeps the
  ///     curvature omega / v), then both wheels together to the drive's max_wheel_speed;
  ///  3. the change from the previous output is scaled so that the v, omega and wheel
  ///     accelerations over dt = now - (time of the previous call) stay within limits (the first
  ///     call, or a non-positive / non-finite dt, keeps the previous output, initially zero);
  ///  4. watchdog: when now - last_fresh_observation_stamp > watchdog_timeout_s, or either time is
  ///     not finite, the output is zero at once. Braking immediately bypasses the acceleration
  ///     limit on purpose: when the robot is blind, stopping now is safer than a smooth ramp
  ///     driven by stale commands (the drive's own deceleration limit still applies physically).
  /// The output always satisfies the v, omega and wheel-speed limits.
  geometry::Twist2 filter(const geometry::Twist2& desired, double now,
                          double last_fresh_observation_stamp);

  bool watchdog_tripped() const { return tripped_; }
  /// Forgets the previous output and time (next call starts from rest) and clears the watchdog.
  void reset();

  const Options& options() const { return options_; }
  const geometry::Twist2& last_output() const { return previous_; }

 private:
  // Steps 1-2: limit a desired twist to the velocity and wheel-speed limits.
  geometry::Twist2 saturate(const geometry::Twist2& desired) const;

  Options options_;
  geometry::Twist2 previous_;
  double previous_time_ = 0.0;
  bool has_previous_time_ = false;
  bool tripped_ = false;
};

}  // namespace visnav::robot
