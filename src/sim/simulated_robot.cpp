#include "visnav/sim/simulated_robot.hpp"

#include <cmath>

#include "visnav/core/error.hpp"

namespace visnav::sim {

SimulatedRobot::SimulatedRobot(const robot::DiffDriveParams& params, const geometry::Pose2& start,
                               const robot::OdometryNoise& noise, Rng rng)
    : params_(params),
      noise_(noise),
      rng_(rng),
      true_pose_(start),
      odometry_(params, start, noise) {
  require(std::isfinite(start.x) && std::isfinite(start.y) && std::isfinite(start.theta),
          "simulated robot start pose ({}, {}, {}) must be finite", start.x, start.y, start.theta);
}

void SimulatedRobot::command(const geometry::Twist2& twist) {
  if (!std::isfinite(twist.v) || !std::isfinite(twist.omega)) {
    commanded_ = {};
    return;
  }
  commanded_ = robot::to_wheel_speeds(twist, params_);
}

void SimulatedRobot::step(double dt) {
  require(std::isfinite(dt) && dt >= 0.0, "simulated robot step: dt = {} must be finite and >= 0",
          dt);
  const robot::WheelSpeeds target = robot::saturate_wheels(commanded_, params_.max_wheel_speed);
  wheels_ = robot::limit_wheel_accel(target, wheels_, params_.max_wheel_accel, dt);
  const robot::WheelSpeeds ground = noise_.ground_speeds(wheels_);
  const geometry::Twist2 twist = robot::to_twist(ground, params_);
  true_pose_ = geometry::integrate_arc(true_pose_, twist, dt);
  odometry_.update(ground, dt, rng_);
  time_ += dt;
  distance_ += std::abs(twist.v) * dt;
}

geometry::Twist2 SimulatedRobot::actual_twist() const {
  return robot::to_twist(noise_.ground_speeds(wheels_), params_);
}

void SimulatedRobot::reset(const geometry::Pose2& pose) {
  true_pose_ = pose;
  odometry_.reset(pose);
  commanded_ = {};
  wheels_ = {};
  time_ = 0.0;
  distance_ = 0.0;
}

}  // namespace visnav::sim
