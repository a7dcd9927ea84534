#pragma once
// Training the learned servo's network ("Neural Network Vision-Based Visual Servoing and
// Navigation for KSU-IMR Mobile Robot Using Epipolar Geometry", section V): the data from the
// camera's own simulated views (learning/servo_data.hpp), the ANN_MLP trained on it, and the
// comparison of the commands (posture law) and wheel speeds that the network's estimates give
// against those of the true posture differences, on fresh samples from the same ranges.
#include <nlohmann/json.hpp>
#include <vector>

#include "visnav/control/feature_change_controller.hpp"
#include "visnav/control/learned_controller.hpp"
#include "visnav/learning/mlp.hpp"
#include "visnav/learning/servo_data.hpp"
#include "visnav/robot/diff_drive.hpp"

namespace visnav::learning {

struct ServoTrainingOptions {
  ServoDataOptions data;
  MlpOptions mlp;
  control::PostureGains gains;   ///< the posture law that turns postures into commands
  robot::DiffDriveParams drive;  ///< for the wheel speeds of those commands
  DataProgress data_progress;
  TrainProgress train_progress;
};

struct ServoTraining {
  Mlp mlp;
  TrainResult result;
  int samples = 0;
  int rejected = 0;
  double data_seconds = 0.0;
  /// Over the validation split: RMS of the difference between the command from the network's
  /// posture estimate and the command from the true one (the same posture law), and of the wheel
  /// speeds (rad/s) that follow (the paper's "difference in wheel motors movements").
  double command_rms_v = 0.0, command_rms_omega = 0.0, wheel_rms = 0.0;
  /// The samples behind wheel_rms: wheel speeds from the network's estimate and from the true
  /// pose difference, one pair per comparison sample.
  std::vector<robot::WheelSpeeds> wheels_learned, wheels_true;
  nlohmann::json to_json() const;
};

/// Generates the data for `geometry` and trains the network.
ServoTraining train_servo_model(const ServoGeometry& geometry, const ServoTrainingOptions& options);

/// The paper's learning problem (generate_feature_change_data: differential feature changes ->
/// differential posture changes) and its network; the comparison of commands is of (19)-(20),
/// control::feature_change_command with `gains`, on the network's posture change against the
/// true one (options.gains, the posture law, is not used).
ServoTraining train_feature_change_model(const ServoGeometry& geometry,
                                         const ServoTrainingOptions& options,
                                         const control::FeatureChangeGains& gains);

}  // namespace visnav::learning
