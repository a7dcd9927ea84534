#pragma once
// The robot seam of the loop: the simulated robot and hardware adapters implement it.
#include <string_view>

#include "visnav/geometry/pose2.hpp"

namespace visnav::robot {

class Robot {
 public:
  virtual ~Robot() = default;
  /// Requests a body twist (already safety-filtered by the caller).
  virtual void command(const geometry::Twist2& twist) = 0;
  /// The robot's own dead-reckoning pose estimate (not ground truth).
  virtual geometry::Pose2 odometry() const = 0;
  /// Requests zero velocity.
  virtual void stop() = 0;
  /// Called by the loop just before each command() with the loop time and the controller's
  /// phase and status, for adapters that forward them (JSON lines, UDP); ignored by default.
  virtual void annotate(double /*t*/, std::string_view /*phase*/, std::string_view /*status*/) {}
};

}  // namespace visnav::robot
