// The colour square's corners as features of known height: the heights are the poster's, and
// least squares (1.5) through them is exact for a level and for a pitched camera.
#include "visnav/estimation/square_features.hpp"

#include <gtest/gtest.h>

#include "visnav/core/error.hpp"
#include "visnav/core/rng.hpp"
#include "visnav/estimation/known_height.hpp"
#include "visnav/geometry/se3.hpp"
#include "visnav/robot/camera_mount.hpp"

namespace visnav::estimation {
namespace {

using geometry::Pose2;

TEST(SquareFeatures, HeightsAreTheCornersOfTheVerticalSquare) {
  const auto h = square_corner_heights(0.3, 0.2);
  ASSERT_EQ(h.size(), 4u);
  EXPECT_DOUBLE_EQ(h[0], 0.4);  // TL
  EXPECT_DOUBLE_EQ(h[1], 0.4);  // TR
  EXPECT_DOUBLE_EQ(h[2], 0.2);  // BR
  EXPECT_DOUBLE_EQ(h[3], 0.2);  // BL
  EXPECT_THROW(square_corner_heights(0.05, 0.2), Error);
  EXPECT_THROW(square_corner_heights(0.3, 0.0), Error);
}

TEST(SquareFeatures, ObservationGivesAllFourCornersOrNone) {
  vision::Observation o;
  o.valid = true;
  o.points = {{1, 2}, {3, 4}, {5, 6}, {7, 8}};
  const auto px = square_corner_pixels(o);
  ASSERT_EQ(px.size(), 4u);
  EXPECT_EQ(*px[2], Eigen::Vector2d(5, 6));
  o.valid = false;
  EXPECT_TRUE(square_corner_pixels(o).empty());
}

// A 0.2 m poster facing -x at x = 3 m (centre 0.3 m up), seen from a camera 0.3 m up: level,
// and pitched 8 deg down. The pixels are the projection of the true corners in the detector's
// order; through the known heights they localise the robot exactly.
TEST(SquareFeatures, LeastSquaresIsExactForLevelAndPitchedCameras) {
  const camera::PinholeCamera cam({300, 300, 159.5, 119.5, 320, 240});
  const std::array<Eigen::Vector3d, 4> corners{
      Eigen::Vector3d(3.0, 0.1, 0.4), {3.0, -0.1, 0.4}, {3.0, -0.1, 0.2}, {3.0, 0.1, 0.2}};
  const auto heights = square_corner_heights(0.3, 0.2);
  const Pose2 world_T_goal{2.2, 0.0, 0.0};
  for (const double pitch_deg : {0.0, 8.0}) {
    robot::CameraMount mount;
    mount.position = {0.1, 0.0, 0.3};
    mount.pitch = geometry::deg2rad(pitch_deg);
    const Eigen::Isometry3d robot_T_camera = mount.robot_T_camera();
    auto ground = [&](const Pose2& robot, std::size_t i) {
      const Eigen::Vector3d c =
          (geometry::to_isometry(robot) * robot_T_camera).inverse() * corners[i];
      const Eigen::Vector2d px = cam.project(c);
      const auto p = point_at_known_height(cam, robot_T_camera, px, heights[i]);
      EXPECT_TRUE(p.has_value());
      return std::make_pair(px, Eigen::Vector2d(p->head<2>()));
    };
    Rng rng(5);
    for (int k = 0; k < 10; ++k) {
      const Pose2 truth{rng.uniform(0.3, 1.5), rng.uniform(-0.6, 0.6), rng.uniform(-0.3, 0.3)};
      std::vector<Eigen::Vector2d> goal_points, robot_points;
      std::array<Eigen::Vector2d, 4> px;
      for (std::size_t i = 0; i < 4; ++i) {
        goal_points.push_back(ground(world_T_goal, i).second);
        const auto [p, r] = ground(truth, i);
        px[i] = p;
        robot_points.push_back(r);
      }
      // The detector's order: TL is up and left of BR in the image.
      EXPECT_LT(px[0].x(), px[1].x());
      EXPECT_LT(px[0].y(), px[3].y());
      EXPECT_LT(px[1].y(), px[2].y());
      const Pose2 goal_T_robot = localise_least_squares(goal_points, robot_points).pose;
      const Pose2 expected = world_T_goal.inverse() * truth;
      EXPECT_NEAR(goal_T_robot.x, expected.x, 1e-9) << pitch_deg;
      EXPECT_NEAR(goal_T_robot.y, expected.y, 1e-9) << pitch_deg;
      EXPECT_NEAR(goal_T_robot.theta, expected.theta, 1e-9) << pitch_deg;
    }
    // Control: a height 2 cm off moves the point by centimetres (the heights carry the depth).
    if (pitch_deg > 0) {
      const auto [p, r] = ground(Pose2{1.0, 0.2, 0.1}, 0);
      const auto wrong = point_at_known_height(cam, robot_T_camera, p, heights[0] + 0.02);
      EXPECT_GT((wrong->head<2>() - r).norm(), 0.01);
    }
  }
}

}  // namespace
}  // namespace visnav::estimation
