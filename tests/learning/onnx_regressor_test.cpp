// learning::OnnxGoalRegressor: the learned servo's network trained elsewhere, run by OpenCV's dnn
// module. The tiny model (scripts/make-tiny-onnx) is recomputed by hand from its weights, checked
// to regress the goal of the built-in scenario's geometry, and torch's own exports
// (scripts/make-torch-onnx) must give torch's outputs; each broken model is a one-line error.
#include "visnav/learning/onnx_regressor.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "visnav/core/error.hpp"
#include "visnav/core/rng.hpp"
#include "visnav/geometry/se3.hpp"
#include "visnav/learning/servo_data.hpp"

namespace visnav::learning {
namespace {

namespace fs = std::filesystem;
const std::string kModels = std::string(VISNAV_SOURCE_DIR) + "/data/models/";

nlohmann::json read_json(const std::string& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

Eigen::MatrixXd to_matrix(const nlohmann::json& rows) {
  Eigen::MatrixXd m(rows.size(), rows.at(0).size());
  for (int r = 0; r < m.rows(); ++r)
    for (int c = 0; c < m.cols(); ++c) m(r, c) = rows.at(r).at(c).get<double>();
  return m;
}

Eigen::VectorXd to_vector(const nlohmann::json& values) {
  Eigen::VectorXd v(values.size());
  for (int i = 0; i < v.size(); ++i) v[i] = values.at(i).get<double>();
  return v;
}

/// The tiny model's graph, Sub -> Div -> Gemm -> Relu -> Gemm, in double from its weights.
struct TinyWeights {
  Eigen::VectorXd mean, scale, b1, b2;
  Eigen::MatrixXd W1, W2;
  Eigen::Vector3d forward(const Eigen::VectorXd& x) const {
    const Eigen::VectorXd z = (x - mean).cwiseQuotient(scale);
    const Eigen::VectorXd h = (W1 * z + b1).cwiseMax(0.0);
    return W2 * h + b2;
  }
};

TinyWeights tiny_weights() {
  const nlohmann::json j = read_json(kModels + "tiny_servo.json");
  return {to_vector(j["mean"]), to_vector(j["scale"]), to_vector(j["b1"]),
          to_vector(j["b2"]),   to_matrix(j["W1"]),    to_matrix(j["W2"])};
}

/// scenarios/learned-servo.yaml's geometry, on which the tiny model was fitted: squares A at
/// (3.0, 0.2) and B at (2.8, -0.2), centres 0.3 m up, side 0.2 m, facing -x.
ServoGeometry scenario_geometry() {
  ServoGeometry g;
  g.camera = camera::PinholeCamera(camera::Intrinsics{300, 300, 159.5, 119.5, 320, 240});
  g.robot_T_camera =
      geometry::make_isometry(geometry::body_R_optical(), Eigen::Vector3d(0.1, 0.0, 0.3));
  g.goal = {1.8, 0.0, 0.0};
  for (const auto& [x, yc] : {std::pair{3.0, 0.2}, std::pair{2.8, -0.2}}) {
    g.points.push_back({x, yc + 0.1, 0.4});  // TL: the robot's left, top
    g.points.push_back({x, yc - 0.1, 0.4});
    g.points.push_back({x, yc - 0.1, 0.2});
    g.points.push_back({x, yc + 0.1, 0.2});
  }
  return g;
}

std::string error_of(const std::string& path) {
  try {
    OnnxGoalRegressor r(path);
  } catch (const visnav::Error& e) {
    return e.what();
  }
  return "(no error)";
}

class OnnxRegressorErrors : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("visnav_onnx_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string write(const std::string& name, const std::string& bytes) const {
    const std::string path = (dir_ / name).string();
    std::ofstream(path, std::ios::binary) << bytes;
    return path;
  }
  fs::path dir_;
};

void expect_one_line(const std::string& message, const std::string& part) {
  EXPECT_NE(message.find(part), std::string::npos) << message;
  EXPECT_EQ(message.find('\n'), std::string::npos) << message;
}

}  // namespace

TEST(OnnxRegressor, TinyModelGivesTheForwardPassComputedByHand) {
  const OnnxGoalRegressor r(kModels + "tiny_servo.onnx");
  const TinyWeights w = tiny_weights();
  ASSERT_EQ(w.W1.rows(), 64);
  ASSERT_EQ(w.W1.cols(), kServoInputs);
  ASSERT_EQ(w.W2.rows(), kServoOutputs);
  Rng rng(3);
  double worst = 0, spread = 0;
  for (int i = 0; i < 50; ++i) {
    Eigen::VectorXd x(kServoInputs);
    for (int k = 0; k < kServoPoints; ++k)
      x.segment<3>(3 * k) << rng.uniform(0, 320), rng.uniform(0, 240), rng.uniform(10, 90);
    const Eigen::Vector3d ours = r.predict(x), hand = w.forward(x);
    worst = std::max(worst, (ours - hand).cwiseAbs().maxCoeff());
    spread = std::max(spread, hand.cwiseAbs().maxCoeff());
  }
  EXPECT_LT(worst, 1e-4);  // float32 in the graph, double by hand
  EXPECT_GT(spread, 0.1);  // control: the outputs are not all near zero
}

TEST(OnnxRegressor, TinyModelRegressesTheGoalOfTheBuiltInScenario) {
  const OnnxGoalRegressor r(kModels + "tiny_servo.onnx");
  const ServoGeometry g = scenario_geometry();
  const auto at_goal = project_servo_points(g, g.goal, 0);
  ASSERT_TRUE(at_goal);
  const geometry::Pose2 zero = r.goal_in_robot(*at_goal);
  EXPECT_LT(std::hypot(zero.x, zero.y), 0.02);
  EXPECT_LT(std::abs(zero.theta), 0.02);
  // Postures of the training region: the fit's validation RMS is about 1 cm and 0.6 deg.
  Rng rng(5);
  Eigen::Vector3d sq = Eigen::Vector3d::Zero();
  int n = 0;
  while (n < 300) {
    const geometry::Pose2 pose =
        g.goal * geometry::Pose2{-rng.uniform(0.0, 1.0), rng.uniform(-0.3, 0.3),
                                 geometry::deg2rad(rng.uniform(-20, 20))};
    const auto px = project_servo_points(g, pose, 3.0);
    if (!px) continue;
    const geometry::Pose2 est = r.goal_in_robot(*px);
    const Eigen::Vector3d truth = servo_label(pose, g.goal);
    sq += (Eigen::Vector3d(est.x, est.y, est.theta) - truth).cwiseAbs2();
    ++n;
  }
  const Eigen::Vector3d rms = (sq / n).cwiseSqrt();
  EXPECT_LT(rms[0], 0.03) << rms.transpose();
  EXPECT_LT(rms[1], 0.03) << rms.transpose();
  EXPECT_LT(rms[2], 0.03) << rms.transpose();
}

TEST(OnnxRegressor, TorchExportsGiveTorchsOutputs) {
  const nlohmann::json ref = read_json(kModels + "torch_servo_reference.json");
  const Eigen::MatrixXd X = to_matrix(ref["inputs"]), Y = to_matrix(ref["outputs"]);
  ASSERT_EQ(X.cols(), kServoInputs);
  ASSERT_EQ(Y.cols(), kServoOutputs);
  for (const char* file : {"torch_servo_opset11.onnx", "torch_servo_opset13.onnx"}) {
    const OnnxGoalRegressor r(kModels + file);
    for (int i = 0; i < X.rows(); ++i) {
      const Eigen::Vector3d y = r.predict(X.row(i).transpose());
      EXPECT_LT((y - Y.row(i).transpose()).cwiseAbs().maxCoeff(), 1e-4) << file << " row " << i;
    }
  }
}

TEST(OnnxRegressor, RecognisesOnnxFilesByExtension) {
  EXPECT_TRUE(is_onnx_model_path("models/net.onnx"));
  EXPECT_TRUE(is_onnx_model_path("NET.ONNX"));
  EXPECT_FALSE(is_onnx_model_path("model.yml"));
  EXPECT_FALSE(is_onnx_model_path("net.onnx.yml"));
  EXPECT_FALSE(is_onnx_model_path("onnx"));
}

TEST_F(OnnxRegressorErrors, MissingFile) {
  const std::string path = (dir_ / "absent.onnx").string();
  const std::string e = error_of(path);
  expect_one_line(e, path);
  expect_one_line(e, "no such file");
}

TEST_F(OnnxRegressorErrors, GarbageIsNotAReadableModel) {
  const std::string e = error_of(write("garbage.onnx", "\x08\xff\x12\x03not a protobuf at all"));
  expect_one_line(e, "garbage.onnx: not a readable ONNX model (");
}

TEST_F(OnnxRegressorErrors, TruncatedModelIsNotReadable) {
  std::ifstream in(kModels + "tiny_servo.onnx", std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_GT(bytes.size(), 1000u);
  expect_one_line(error_of(write("cut.onnx", bytes.substr(0, bytes.size() / 2))),
                  "cut.onnx: not a readable ONNX model (");
}

TEST_F(OnnxRegressorErrors, UnsupportedOperatorIsNotReadable) {
  const std::string e = error_of(kModels + "tiny_unsupported_op.onnx");
  expect_one_line(e, "tiny_unsupported_op.onnx: not a readable ONNX model (Node [Clip");
  expect_one_line(e, "docs/learned-servoing.md");
}

TEST_F(OnnxRegressorErrors, WrongOutputCount) {
  expect_one_line(error_of(kModels + "tiny_wrong_outputs.onnx"),
                  "tiny_wrong_outputs.onnx: the network gives 2 outputs, the learned servo needs "
                  "3 (dx, dy, dtheta)");
}

TEST_F(OnnxRegressorErrors, WrongInputCount) {
  expect_one_line(error_of(kModels + "tiny_wrong_inputs.onnx"),
                  "tiny_wrong_inputs.onnx: the network does not run on the learned servo's 24 "
                  "inputs (float32 [1, 24], servo_features)");
}

TEST_F(OnnxRegressorErrors, NonFiniteOutputs) {
  expect_one_line(error_of(kModels + "tiny_nan_outputs.onnx"),
                  "tiny_nan_outputs.onnx: the network gives non-finite outputs");
}

}  // namespace visnav::learning
