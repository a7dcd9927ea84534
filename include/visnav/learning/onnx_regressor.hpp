#pragma once
// A goal regressor trained elsewhere (PyTorch, ...) and exported to ONNX, run by OpenCV's dnn
// module on the CPU: the learned servo (KSU-IMR paper, section V) with another network behind the
// same control::GoalRegressor seam as MlpGoalRegressor (docs/learned-servoing.md, "Models trained
// elsewhere (ONNX)").
//
// Contract of the model file:
// - input: float32 [1, 24], the raw learning::servo_features (per point u, v in pixels and the
//   apparent vertical edge in pixels, points in the order of servo_data.hpp); nothing is scaled
//   outside the graph, so any normalisation lives inside it (e.g. Sub and Div by constants);
// - output: float32 [1, 3], the goal in the robot frame: dx (m), dy (m), dtheta (rad); dtheta is
//   wrapped to +-pi here.
// Operators: those OpenCV 4.6's ONNX importer reads. Torch 1.13 exports (opsets 9-17) of Gemm,
// Sub, Div, Mul, Tanh, Relu, LeakyRelu, Elu, Sigmoid, Softplus, Erf (GELU), BatchNormalization
// load and agree with torch; Clip with min/max inputs (torch.clamp, Hardtanh) and LayerNorm are
// rejected, and float64 graphs are not read (docs/learned-servoing.md has the details).
#include <memory>
#include <span>
#include <string>

#include "visnav/control/learned_controller.hpp"

namespace visnav::learning {

class OnnxGoalRegressor : public control::GoalRegressor {
 public:
  /// Loads `path` and runs it once on a zero input. Throws visnav::Error (one line, naming the
  /// file) when the file is missing, is not an ONNX model OpenCV can read, does not take 24
  /// inputs, does not give 3 outputs, or gives non-finite ones.
  explicit OnnxGoalRegressor(const std::string& path);
  ~OnnxGoalRegressor() override;
  OnnxGoalRegressor(const OnnxGoalRegressor&) = delete;
  OnnxGoalRegressor& operator=(const OnnxGoalRegressor&) = delete;

  /// servo_features(pixels) through the network. Throws visnav::Error on non-finite outputs.
  geometry::Pose2 goal_in_robot(std::span<const Eigen::Vector2d> pixels) const override;
  /// The raw network: 24 features -> 3 outputs (no wrapping).
  Eigen::Vector3d predict(const Eigen::VectorXd& features) const;
  const std::string& path() const { return path_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::string path_;
};

/// True when `path` names an ONNX model by its extension (".onnx", any case).
bool is_onnx_model_path(const std::string& path);

}  // namespace visnav::learning
