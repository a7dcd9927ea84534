#include "visnav/learning/servo_data.hpp"

#include <gtest/gtest.h>

#include "servo_test_geometry.hpp"
#include "visnav/core/error.hpp"
#include "visnav/geometry/se3.hpp"
#include "visnav/learning/goal_regressor.hpp"

namespace visnav::learning {
namespace {

TEST(ServoData, FeaturesAreUvAndApparentEdgeLength) {
  const ServoGeometry g = test_geometry();
  const auto px = project_servo_points(g, g.goal, 0.0);
  ASSERT_TRUE(px.has_value());
  const Eigen::VectorXd f = servo_features(*px);
  ASSERT_EQ(f.size(), kServoInputs);
  EXPECT_DOUBLE_EQ(f[0], (*px)[0].x());
  EXPECT_DOUBLE_EQ(f[1], (*px)[0].y());
  // Square A at depth 1.1 m from the camera: edge 300 * 0.2 / 1.1 px.
  EXPECT_NEAR(f[2], 300 * 0.2 / 1.1, 1e-9);
  EXPECT_NEAR(f[3 * 4 + 2], 300 * 0.2 / 0.9, 1e-9);  // square B, 0.9 m
  // TL of A is left of TR of A on screen.
  EXPECT_LT((*px)[0].x(), (*px)[1].x());
  std::vector<Eigen::Vector2d> seven(px->begin(), px->begin() + 7);
  EXPECT_THROW(servo_features(seven), Error);
}

TEST(ServoData, LabelIsGoalInRobotFrame) {
  const Eigen::Vector3d l = servo_label({1.0, 0.5, M_PI / 2}, {1.0, 1.5, M_PI / 2});
  EXPECT_NEAR(l.x(), 1.0, 1e-12);  // 1 m straight ahead of a robot facing +y
  EXPECT_NEAR(l.y(), 0.0, 1e-12);
  EXPECT_NEAR(l.z(), 0.0, 1e-12);
}

TEST(ServoData, ReproducibleFromTheSeedAndInRange) {
  const ServoGeometry g = test_geometry();
  ServoDataOptions o;
  o.samples = 300;
  int last = 0;
  const ServoData a = generate_servo_data(g, o, [&](int done, int) { last = done; });
  const ServoData b = generate_servo_data(g, o);
  EXPECT_EQ(last, 300);
  EXPECT_EQ(a.X, b.X);
  EXPECT_EQ(a.Y, b.Y);
  o.seed = 2;
  const ServoData c = generate_servo_data(g, o);
  EXPECT_NE(a.X, c.X);
  for (int i = 0; i < a.Y.rows(); ++i) {
    EXPECT_GE(a.Y(i, 0), o.behind_min_m - o.lateral_m - 1e-9);
    EXPECT_LE(std::abs(a.Y(i, 2)), geometry::deg2rad(o.heading_deg) + 1e-9);
  }
  // Impossible ranges: the target is never seen, an error rather than a hang.
  o.behind_min_m = -6;  // beyond the target, facing away from it
  o.behind_max_m = -5;
  EXPECT_THROW(generate_servo_data(g, o), Error);
}

TEST(EpipolarRotation, SignAndSizeOfTheYawToTheGoalView) {
  const ServoGeometry g = test_geometry();
  const auto goal_px = project_servo_points(g, g.goal, 0.0);
  ASSERT_TRUE(goal_px);
  for (double yaw_deg : {-12.0, -4.0, 5.0, 10.0}) {
    const geometry::Pose2 pose{1.0, 0.2, geometry::deg2rad(yaw_deg)};
    const auto px = project_servo_points(g, pose, 0.0);
    ASSERT_TRUE(px) << yaw_deg;
    const auto r = epipolar_rotation(g.camera.intrinsics(), *goal_px, *px);
    ASSERT_TRUE(r) << yaw_deg;
    EXPECT_NEAR(geometry::rad2deg(*r), yaw_deg, 0.5) << yaw_deg;
  }
  // At the goal itself there is no translation: no rotation estimate.
  EXPECT_FALSE(epipolar_rotation(g.camera.intrinsics(), *goal_px, *goal_px));
}

}  // namespace
}  // namespace visnav::learning

namespace visnav::learning {
namespace {

TEST(FeatureChangeData, InputIsTheFeatureChangeLabelThePostureChange) {
  const ServoGeometry g = test_geometry();
  ServoDataOptions o;
  o.samples = 300;
  o.pixel_noise = 0.0;
  const ServoData d = generate_feature_change_data(g, o);
  ASSERT_EQ(d.X.rows(), 300);
  int checked = 0;
  for (Eigen::Index i = 0; i < d.X.rows(); ++i) {
    // Recover the desired posture from the label and check the input against both views.
    const geometry::Pose2& pose = d.poses[static_cast<std::size_t>(i)];
    const geometry::Pose2 desired = pose * geometry::Pose2{d.Y(i, 0), d.Y(i, 1), d.Y(i, 2)};
    const auto now = project_servo_points(g, pose, 0);
    const auto then = project_servo_points(g, desired, 0);
    ASSERT_TRUE(now && then);
    const Eigen::VectorXd change = servo_features(*then) - servo_features(*now);
    EXPECT_LT((change - d.X.row(i).transpose()).cwiseAbs().maxCoeff(), 1e-6);
    ++checked;
  }
  EXPECT_EQ(checked, 300);
  // Both kinds of pairs: far goals (> 0.2 m) and small motions (< 0.16 m).
  const Eigen::ArrayXd dist = d.Y.leftCols(2).rowwise().norm().array();
  EXPECT_GT((dist > 0.2).count(), 60);
  EXPECT_GT((dist < 0.16).count(), 100);
  // Same seed, same data.
  EXPECT_EQ(generate_feature_change_data(g, o).X, d.X);
}

}  // namespace
}  // namespace visnav::learning
