#pragma once
// The network behind control::LearnedController (control/ cannot depend on learning/, so the
// controller takes this through control::GoalRegressor), and the epipolar rotation the paper
// removes first.
#include <optional>
#include <span>

#include "visnav/camera/pinhole.hpp"
#include "visnav/control/feature_change_controller.hpp"
#include "visnav/control/learned_controller.hpp"
#include "visnav/learning/mlp.hpp"

namespace visnav::learning {

/// servo_features -> Mlp -> (dx, dy, dtheta). Throws visnav::Error unless the network takes
/// kServoInputs and gives kServoOutputs values.
class MlpGoalRegressor : public control::GoalRegressor {
 public:
  explicit MlpGoalRegressor(Mlp mlp);
  geometry::Pose2 goal_in_robot(std::span<const Eigen::Vector2d> pixels) const override;
  const Mlp& mlp() const { return mlp_; }

 private:
  Mlp mlp_;
};

/// The paper's network behind control::FeatureChangeController: servo_features(desired) -
/// servo_features(current), the differential feature change, -> Mlp -> the differential posture
/// change (dx, dy, dtheta). Throws visnav::Error unless the network takes kServoInputs and gives
/// kServoOutputs values.
class MlpFeatureChangeRegressor : public control::FeatureChangeRegressor {
 public:
  explicit MlpFeatureChangeRegressor(Mlp mlp);
  geometry::Pose2 posture_change(std::span<const Eigen::Vector2d> current,
                                 std::span<const Eigen::Vector2d> desired) const override;

 private:
  Mlp mlp_;
};

/// Yaw of the current camera relative to the goal camera (radians, positive = turned left) from
/// the planar-motion essential matrix (vision::planar_motion_fundamental) of corresponding points
/// under intrinsics `K` (what the system believes). nullopt when the estimate is degenerate (too
/// few points, no translation).
std::optional<double> epipolar_rotation(const camera::Intrinsics& K,
                                        std::span<const Eigen::Vector2d> goal_pixels,
                                        std::span<const Eigen::Vector2d> current_pixels);

}  // namespace visnav::learning
