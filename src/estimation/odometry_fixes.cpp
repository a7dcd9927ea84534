#include "visnav/estimation/odometry_fixes.hpp"

namespace visnav::estimation {

using geometry::Pose2;

Estimate OdometryWithFixes::update(const Pose2& odometry, const std::optional<Pose2>& fix) {
  if (fix) {
    if (!fixed_) {
      map_T_odom_ = *fix * odometry.inverse();
    } else {
      const Pose2 pred = map_T_odom_ * odometry;
      const double g = gain_;
      const Pose2 blended{pred.x + g * (fix->x - pred.x), pred.y + g * (fix->y - pred.y),
                          pred.theta + g * geometry::wrap_angle(fix->theta - pred.theta)};
      map_T_odom_ = blended * odometry.inverse();
    }
    fixed_ = true;
    ++fixes_;
  }
  Estimate e;
  e.valid = fixed_;
  e.pose = map_T_odom_ * odometry;
  return e;
}

}  // namespace visnav::estimation
