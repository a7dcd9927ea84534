// The learned servo's perception, training and model cache (moved here from the system's glue).
#include "visnav/learning/servo_training.hpp"

#include <gtest/gtest.h>
#include <stdlib.h>

#include <filesystem>
#include <opencv2/imgproc.hpp>

#include "servo_test_geometry.hpp"
#include "visnav/core/error.hpp"
#include "visnav/learning/goal_regressor.hpp"
#include "visnav/learning/model_cache.hpp"
#include "visnav/learning/servo_perception.hpp"

namespace visnav::learning {
namespace {

namespace fs = std::filesystem;

const camera::Intrinsics kK{300, 300, 159.5, 119.5, 320, 240};

/// A grey image with a red square (A) of `side_px` centred at (100, 120) and a blue one (B) at
/// (220, 120), drawn only if `with_blue`.
cv::Mat two_squares(int side_px, bool with_blue = true) {
  cv::Mat img(240, 320, CV_8UC3, cv::Scalar(128, 128, 128));
  const int h = side_px / 2;
  cv::rectangle(img, cv::Rect(100 - h, 120 - h, side_px, side_px), cv::Scalar(0, 0, 255),
                cv::FILLED);
  if (with_blue)
    cv::rectangle(img, cv::Rect(220 - h, 120 - h, side_px, side_px), cv::Scalar(255, 0, 0),
                  cv::FILLED);
  return img;
}

TEST(LearnedServoPerception, FindsBothSquaresAndTheirDepths) {
  LearnedServoPerception p(20, kK, 0.2);
  camera::Frame f;
  f.image = two_squares(30);
  f.stamp = 1.5;
  const vision::Observation o = p.process(f);
  ASSERT_TRUE(o.valid) << o.status;
  EXPECT_EQ(o.stamp, 1.5);
  ASSERT_EQ(o.points.size(), 8u);
  EXPECT_LT(o.points[0].x(), 160);  // square A (red) first, on the left
  EXPECT_GT(o.points[4].x(), 160);
  ASSERT_EQ(o.depths.size(), 8u);
  // A 0.2 m square 30 px wide at f = 300 px: 2 m away (within the corners' pixel quantisation).
  for (double z : o.depths) EXPECT_NEAR(z, 2.0, 0.1);
  EXPECT_NE(o.payload_as<control::LearnedServoObservation>(), nullptr);
}

TEST(LearnedServoPerception, NamesTheMissingSquare) {
  LearnedServoPerception p(20, kK, 0.2);
  camera::Frame f;
  f.image = two_squares(30, /*with_blue=*/false);
  const vision::Observation o = p.process(f);
  EXPECT_FALSE(o.valid);
  EXPECT_NE(o.status.find("square B (blue)"), std::string::npos) << o.status;
}

TEST(SquareDepths, ExactForSquaresFacingTheCamera) {
  const camera::PinholeCamera cam(kK);
  std::vector<Eigen::Vector2d> px;
  for (const double z : {2.0, 1.25}) {  // square A at 2 m, B at 1.25 m, both 0.2 m
    for (const auto& [x, y] :
         {std::pair{-0.1, -0.1}, std::pair{0.1, -0.1}, std::pair{0.1, 0.1}, std::pair{-0.1, 0.1}})
      px.push_back(cam.normalized_to_pixel({x / z, y / z}));
  }
  const std::vector<double> d = square_depths(kK, px, 0.2);
  ASSERT_EQ(d.size(), 8u);
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(d[i], 2.0, 1e-9);
  for (int i = 4; i < 8; ++i) EXPECT_NEAR(d[i], 1.25, 1e-9);
}

TEST(ServoTraining, TrainsAndComparesTheCommandsReproducibly) {
  ServoTrainingOptions o;
  o.data.samples = 200;
  o.mlp.hidden = {8, 8};
  o.mlp.max_epochs = 30;
  const ServoTraining a = train_servo_model(test_geometry(), o);
  EXPECT_GT(a.samples, 0);
  EXPECT_GT(a.result.train_samples, 0);
  EXPECT_EQ(a.wheels_learned.size(), a.wheels_true.size());
  EXPECT_GT(a.wheels_true.size(), 0u);
  EXPECT_TRUE(std::isfinite(a.wheel_rms));
  EXPECT_GT(a.wheel_rms, 0.0);
  const nlohmann::json j = a.to_json();
  EXPECT_EQ(j["samples"], a.samples);
  EXPECT_EQ(j["curve"].size(), a.result.curve.size());
  // Same options, same seed: the same network and the same comparison.
  const ServoTraining b = train_servo_model(test_geometry(), o);
  EXPECT_EQ(a.wheel_rms, b.wheel_rms);
  EXPECT_EQ(a.result.validation_mse, b.result.validation_mse);
}

TEST(FeatureChangeTraining, LearnsTheDirectionOfAPostureChangeByBackprop) {
  // The paper's problem: feature changes -> posture changes, backpropagation.
  ServoTrainingOptions o;
  o.data.samples = 1500;
  o.mlp.method = TrainMethod::kBackprop;
  o.mlp.hidden = {12, 12};
  o.mlp.max_epochs = 150;
  const control::FeatureChangeGains gains;
  const ServoTraining t = train_feature_change_model(test_geometry(), o, gains);
  ASSERT_GT(t.result.curve.size(), 1u);
  EXPECT_LT(t.result.curve.back().train_mse, t.result.curve.front().train_mse);
  EXPECT_TRUE(std::isfinite(t.wheel_rms));
  const MlpFeatureChangeRegressor net(t.mlp);
  const ServoGeometry g = test_geometry();
  // 0.3 m forward and turning 10 deg left, 0.8 m behind the goal: the signs of dx and dtheta.
  const geometry::Pose2 pose{1.0, 0.0, 0.0};
  const auto now = project_servo_points(g, pose, 0);
  const auto ahead = project_servo_points(g, pose * geometry::Pose2{0.3, 0.0, 0.0}, 0);
  const auto left = project_servo_points(g, pose * geometry::Pose2{0.0, 0.0, 0.17}, 0);
  ASSERT_TRUE(now && ahead && left);
  const geometry::Pose2 a = net.posture_change(*now, *ahead);
  EXPECT_GT(a.x, 0.15);
  EXPECT_LT(std::abs(a.theta), 0.1);
  const geometry::Pose2 l = net.posture_change(*now, *left);
  EXPECT_GT(l.theta, 0.08);
  EXPECT_LT(std::abs(l.x), 0.15);
  // No change, no motion (near zero).
  const geometry::Pose2 z = net.posture_change(*now, *now);
  EXPECT_LT(std::abs(z.x), 0.05);
  EXPECT_LT(std::abs(z.theta), 0.05);
}

TEST(ModelCache, FollowsTheEnvironmentAndStoresWhole) {
  const fs::path dir = fs::temp_directory_path() /
                       ("visnav_model_cache_test_" +
                        std::to_string(::testing::UnitTest::GetInstance()->random_seed()));
  fs::remove_all(dir);
  ::setenv("VISNAV_CACHE_DIR", dir.c_str(), 1);
  EXPECT_EQ(model_cache_dir(), dir);
  ServoTrainingOptions o;
  o.data.samples = 60;
  o.mlp.hidden = {4, 4};
  o.mlp.max_epochs = 10;
  const ServoTraining t = train_servo_model(test_geometry(), o);
  const std::string path = (model_cache_dir() / "sub" / "m.yml").string();
  store_model(t.mlp, path);  // creates the folder
  ASSERT_TRUE(fs::exists(path));
  for (const auto& e : fs::directory_iterator(fs::path(path).parent_path()))
    EXPECT_EQ(e.path().filename(), "m.yml");  // no temporary left behind
  const Mlp back = Mlp::load(path, kServoInputs, kServoOutputs);
  const Eigen::MatrixXd x = Eigen::MatrixXd::Constant(1, kServoInputs, 0.1);
  EXPECT_EQ(back.predict_rows(x), t.mlp.predict_rows(x));
  ::unsetenv("VISNAV_CACHE_DIR");
  fs::remove_all(dir);
}

}  // namespace
}  // namespace visnav::learning
