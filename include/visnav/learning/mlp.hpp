#pragma once
// A multilayer perceptron for regression on OpenCV's cv::ml::ANN_MLP, as the KSU-IMR paper's
// network (section V): two hidden layers, backpropagation on the sum-of-squares error (23) or
// RPROP, input and output scaling, a validation split with early stopping, and a model file that
// carries its scaling. Traps of ANN_MLP handled here (docs/learned-servoing.md):
// - SIGMOID_SYM with parameters (0, 0) is f(x) = beta (1 - e^-ax) / (1 + e^-ax), alpha = 2/3,
//   beta = 1.7159: the output layer has it too, so targets are scaled into +-0.95 (well inside
//   +-beta, where the slope is not yet flat);
// - the scaling is ours (standardised inputs, min/max outputs), with NO_INPUT_SCALE and
//   NO_OUTPUT_SCALE, so incremental training (UPDATE_WEIGHTS, for early stopping) never
//   recomputes it and the file holds exactly one scaling;
// - predict() returns the index of the largest output for one sample; we read the output matrix;
// - setLayerSizes() clears the weights, so a loaded model is never reconfigured.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace visnav::learning {

enum class TrainMethod { kBackprop, kRprop };
std::string_view to_string(TrainMethod m);
/// "backprop" | "rprop"; visnav::Error otherwise.
TrainMethod parse_train_method(const std::string& name);

struct MlpOptions {
  std::array<int, 2> hidden{24, 24};  ///< units of the two hidden layers
  TrainMethod method = TrainMethod::kRprop;
  double learning_rate = 0.001;  ///< backprop: weight gradient scale
  double momentum = 0.1;         ///< backprop: momentum
  /// RPROP: initial step. Each check restarts RPROP (ANN_MLP keeps no step sizes across
  /// train() calls), so a small step (not OpenCV's 0.1) keeps the restarts from undoing progress.
  double rprop_dw0 = 0.01;
  int max_epochs = 2000;
  int epochs_per_check = 50;  ///< validation error every this many epochs (at most max_epochs)
  int patience_checks = 6;    ///< stop after this many checks without improvement
  double validation_fraction = 0.2;
  std::uint64_t seed = 1;  ///< weight initialisation and the validation split

  /// Throws visnav::Error naming the bad field.
  void validate() const;
};

struct CurvePoint {
  int epoch = 0;
  double train_mse = 0.0;       ///< (23) on the training split, in the labels' units
  double validation_mse = 0.0;  ///< (23) on the validation split
};

struct TrainResult {
  std::vector<CurvePoint> curve;
  int best_epoch = 0;  ///< epoch of the kept weights (lowest validation error)
  double train_mse = 0.0;
  double validation_mse = 0.0;
  /// Per-output RMS error on the validation split, labels' units.
  std::vector<double> validation_rms;
  double seconds = 0.0;
  int train_samples = 0;
  int validation_samples = 0;
};

/// progress(epoch, max_epochs, train_mse, validation_mse) after each check.
using TrainProgress = std::function<void(int, int, double, double)>;

class Mlp {
 public:
  Mlp();
  ~Mlp();
  Mlp(const Mlp&);
  Mlp& operator=(const Mlp&);
  Mlp(Mlp&&) noexcept;
  Mlp& operator=(Mlp&&) noexcept;

  /// Trains a new network on rows of X (inputs) and Y (labels); replaces any previous one.
  /// Throws visnav::Error on empty, mismatched or non-finite data and bad options.
  TrainResult train(const Eigen::MatrixXd& X, const Eigen::MatrixXd& Y, const MlpOptions& options,
                    const TrainProgress& progress = {});

  /// One sample (size inputs()) -> outputs(), in the labels' units.
  Eigen::VectorXd predict(const Eigen::VectorXd& x) const;
  /// Rows of X -> rows of outputs.
  Eigen::MatrixXd predict_rows(const Eigen::MatrixXd& X) const;

  /// Writes network and scaling (OpenCV YAML/XML by extension). Throws visnav::Error.
  void save(const std::string& path) const;
  /// Reads a file written by save(); visnav::Error on a missing, corrupted, truncated or
  /// inconsistent file, or (when > 0) a network whose sizes differ from the expected ones.
  static Mlp load(const std::string& path, int expected_inputs = 0, int expected_outputs = 0);

  bool trained() const { return inputs_ > 0; }
  int inputs() const { return inputs_; }
  int outputs() const { return outputs_; }
  const std::vector<int>& layer_sizes() const { return layers_; }

 private:
  Eigen::MatrixXd scale_in(const Eigen::MatrixXd& X) const;
  Eigen::MatrixXd scale_out(const Eigen::MatrixXd& Y) const;
  Eigen::MatrixXd unscale_out(const Eigen::MatrixXd& Ys) const;
  /// The scalings above from the training split (inputs Xt, labels Yt).
  void fit_scaling(const Eigen::MatrixXd& Xt, const Eigen::MatrixXd& Yt);
  Eigen::MatrixXd raw_predict(const Eigen::MatrixXd& Xs) const;  // scaled in -> scaled out

  struct Impl;
  std::unique_ptr<Impl> impl_;
  int inputs_ = 0;
  int outputs_ = 0;
  std::vector<int> layers_;
  Eigen::VectorXd in_mean_, in_std_;    // x_s = (x - mean) / std
  Eigen::VectorXd out_mid_, out_half_;  // y_s = 0.95 (y - mid) / half
};

}  // namespace visnav::learning
