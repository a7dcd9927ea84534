#pragma once
// The learned visual servo of "Neural Network Vision-Based Visual Servoing and Navigation for
// KSU-IMR Mobile Robot Using Epipolar Geometry" (sections IV-V): two colour squares give 8 image
// points; the epipolar rotation to the goal view is removed first, then an ANN_MLP trained on the
// camera's own (simulated) views maps the 24-value input to the posture difference, which a
// posture law turns into (v, omega). `controller.type: ibvs` runs the analytic IBVS law on the same
// 8 points and perception, for the comparison in docs/learned-servoing.md; `controller.type:
// network` the paper's own learning problem with the network as the controller
// (control::FeatureChangeController, learning::generate_feature_change_data).
//
// The model: `controller.model` (a path, relative to the scenario file; `*.onnx`: a network trained
// elsewhere, learning::OnnxGoalRegressor, else an ANN_MLP file) or, when empty, a model
// trained on first use from the scenario's training settings into the cache folder
// ($VISNAV_CACHE_DIR, else $XDG_CACHE_HOME/visnav, else ~/.cache/visnav), named by a hash of
// everything that shapes it, so a fresh clone needs no model file and runs deterministically
// from the seed; `visnav train learned-servo` writes the same file.
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "systems/runtime_names.hpp"
#include "visnav/control/feature_change_controller.hpp"
#include "visnav/control/learned_controller.hpp"
#include "visnav/learning/mlp.hpp"
#include "visnav/learning/servo_data.hpp"
#include "visnav/learning/servo_training.hpp"
#include "visnav/sim/renderer.hpp"
#include "visnav/sim/simulated_camera.hpp"
#include "visnav/sim/world.hpp"

namespace visnav::systems {

struct LearnedServoConfig {
  // perception
  int min_area_px = 20;
  /// What the system believes the camera is (the analytic law and the epipolar rotation use it);
  /// default: the scenario's camera. The rendered images always come from the scenario's camera.
  camera::Intrinsics assumed;
  /// The camera mount the analytic law believes (perception.assumed.mount); default: the
  /// scenario's (true) mount, which renders the images and on which the network is trained.
  robot::CameraMount assumed_mount;
  // controller
  enum class Type { kLearned, kIbvs, kNetwork } type = Type::kLearned;
  geometry::Pose2 goal{1.8, 0.0, 0.0};
  std::string model;                            ///< resolved path; empty: the cached default model
  control::LearnedController::Options learned;  ///< regressor and desired pixels set at assembly
  double ibvs_gain = 0.5;
  double ibvs_convergence_px = 1.0;
  double ibvs_stall_time_s = 3.0;
  /// type network (controller.network): regressor and desired pixels set at assembly
  control::FeatureChangeController::Options network;
  // training (controller.training)
  learning::ServoDataOptions data;
  learning::MlpOptions mlp;
};

/// Parses `perception` and `controller` of a learned-servo scenario strictly.
LearnedServoConfig parse_learned_servo_config(const Scenario& scenario);

/// What the network is trained on for this scenario: its true camera, mount, goal and the 8
/// corners of its first two posters.
learning::ServoGeometry learned_servo_geometry(const Scenario& scenario);

/// The cached default model's path for this scenario (see above).
std::string default_learned_model_path(const Scenario& scenario);

struct LearnedTrainOptions {
  int samples = -1;  ///< > 0: overrides controller.training.samples
  int seed = -1;     ///< >= 0: overrides controller.training.seed
  learning::DataProgress data_progress;
  learning::TrainProgress train_progress;
};

using LearnedTraining = learning::ServoTraining;

/// The training report kept beside a model file (MODEL.json): LearnedTraining::to_json() with
/// up to 300 of the compared wheel-speed pairs (`wheels`: [[true left, right], [network left,
/// right]]). Written by visnav train and by a first-use training.
std::string training_report_path(const std::string& model_path);
void write_training_json(const LearnedTraining& training, const std::string& model_path);

/// The training report's pictures, written into `dir` (created): training-loss.svg (error (23)
/// against epoch, training and validation, log10 scale; the kept epoch marked) and
/// command-scatter.svg (wheel speeds from the network's estimate against those from the true
/// pose, with the diagonal). Returns the paths written.
std::vector<std::string> write_training_report(const LearnedTraining& training,
                                               const std::string& dir);

/// Generates the data and trains the network of a learned-servo scenario
/// (learning::train_servo_model on its geometry and training settings;
/// learning::train_feature_change_model for controller.type network).
LearnedTraining train_learned_servo(const Scenario& scenario, const LearnedTrainOptions& options);

/// The registry entry of system `learned-servo`.
SystemInfo learned_servo_system();

class LearnedServoPipeline : public SimulatedPipeline {
 public:
  explicit LearnedServoPipeline(const Scenario& scenario);
  LearnedServoPipeline(const LearnedServoPipeline&) = delete;
  LearnedServoPipeline& operator=(const LearnedServoPipeline&) = delete;

  Loop loop() override;
  const std::vector<Eigen::Vector2d>& desired_pixels() const override {
    return parts_.desired_pixels;
  }
  /// The goal relative to the target: where a moving target has taken it by now.
  geometry::Pose2 goal_pose() const override;
  nlohmann::json metrics(const RunResult& run, const RunLog& log) const override;

 private:
  void make_learned();  // loads or trains the model, builds the learned controller
  void make_network();  // ... the paper's network controller (type network)

  LearnedServoConfig config_;
  std::unique_ptr<sim::SimulatedCamera> sim_camera_;
  SystemParts parts_;
  std::string model_path_;
};

}  // namespace visnav::systems
