#include "visnav/robot/odometry.hpp"

#include <cmath>

#include "visnav/core/error.hpp"

namespace visnav::robot {

void OdometryNoise::validate() const {
  require(std::isfinite(wheel_speed_sigma) && wheel_speed_sigma >= 0.0,
          "odometry wheel_speed_sigma = {} must be finite and >= 0", wheel_speed_sigma);
  require(std::isfinite(slip_left) && slip_left > -1.0 && slip_left < 1.0,
          "odometry slip_left = {} must be in (-1, 1)", slip_left);
  require(std::isfinite(slip_right) && slip_right > -1.0 && slip_right < 1.0,
          "odometry slip_right = {} must be in (-1, 1)", slip_right);
  require(std::isfinite(radius_error) && radius_error > -1.0,
          "odometry radius_error = {} must be finite and > -1", radius_error);
}

WheelSpeeds OdometryNoise::ground_speeds(const WheelSpeeds& rotation) const {
  return {rotation.left * (1.0 - slip_left), rotation.right * (1.0 - slip_right)};
}

WheelOdometry::WheelOdometry(const DiffDriveParams& params, const geometry::Pose2& start,
                             const OdometryNoise& noise)
    : params_(params), assumed_(params), noise_(noise), pose_(start) {
  params_.validate();
  noise_.validate();
  assumed_.wheel_radius = params_.wheel_radius * (1.0 + noise_.radius_error);
}

void WheelOdometry::update(const WheelSpeeds& ground, double dt, Rng& rng) {
  require(std::isfinite(dt) && dt >= 0.0, "odometry update: dt = {} must be finite and >= 0", dt);
  // The wheel turns more than its contact point travels when it slips.
  WheelSpeeds enc{ground.left / (1.0 - noise_.slip_left), ground.right / (1.0 - noise_.slip_right)};
  if (noise_.wheel_speed_sigma > 0.0) {
    enc.left *= 1.0 + noise_.wheel_speed_sigma * rng.normal();
    enc.right *= 1.0 + noise_.wheel_speed_sigma * rng.normal();
  }
  measured_ = enc;
  twist_ = to_twist(enc, assumed_);
  pose_ = geometry::integrate_arc(pose_, twist_, dt);
  distance_ += std::abs(twist_.v) * dt;
}

void WheelOdometry::reset(const geometry::Pose2& pose) {
  pose_ = pose;
  measured_ = {};
  twist_ = {};
  distance_ = 0.0;
}

}  // namespace visnav::robot
