#include "visnav/learning/goal_regressor.hpp"

#include <cmath>

#include "visnav/core/error.hpp"
#include "visnav/learning/servo_data.hpp"
#include "visnav/vision/fundamental.hpp"

namespace visnav::learning {

MlpGoalRegressor::MlpGoalRegressor(Mlp mlp) : mlp_(std::move(mlp)) {
  require(mlp_.inputs() == kServoInputs && mlp_.outputs() == kServoOutputs,
          "learned servo: the network maps {} -> {} values, expected {} -> {}", mlp_.inputs(),
          mlp_.outputs(), kServoInputs, kServoOutputs);
}

geometry::Pose2 MlpGoalRegressor::goal_in_robot(std::span<const Eigen::Vector2d> pixels) const {
  const Eigen::VectorXd y = mlp_.predict(servo_features(pixels));
  return {y[0], y[1], geometry::wrap_angle(y[2])};
}

MlpFeatureChangeRegressor::MlpFeatureChangeRegressor(Mlp mlp) : mlp_(std::move(mlp)) {
  require(mlp_.inputs() == kServoInputs && mlp_.outputs() == kServoOutputs,
          "learned servo: the network maps {} -> {} values, expected {} -> {}", mlp_.inputs(),
          mlp_.outputs(), kServoInputs, kServoOutputs);
}

geometry::Pose2 MlpFeatureChangeRegressor::posture_change(
    std::span<const Eigen::Vector2d> current, std::span<const Eigen::Vector2d> desired) const {
  const Eigen::VectorXd y = mlp_.predict(servo_features(desired) - servo_features(current));
  return {y[0], y[1], geometry::wrap_angle(y[2])};
}

std::optional<double> epipolar_rotation(const camera::Intrinsics& K,
                                        std::span<const Eigen::Vector2d> goal_pixels,
                                        std::span<const Eigen::Vector2d> current_pixels) {
  if (goal_pixels.size() != current_pixels.size() || goal_pixels.size() < 3) return std::nullopt;
  const Eigen::Matrix3d Km = K.matrix();
  // x_current^T F x_goal = 0: the motion from the goal camera to the current one.
  const auto F = vision::planar_motion_fundamental(Km, goal_pixels, current_pixels);
  if (!F || !F->allFinite()) return std::nullopt;
  const vision::PlanarMotion m = vision::planar_motion_from_fundamental(Km, *F);
  if (m.t_xz.squaredNorm() < 0.5) return std::nullopt;  // no translation: theta undefined
  // theta is the yaw of the current camera in REP-103 sign with this argument order (fixed by
  // tests/learning/servo_data_test.cpp against projected views).
  return m.theta;
}

}  // namespace visnav::learning
