// The FOV-path feature: the image of a square's centre is its diagonals' intersection.
#include "visnav/vision/fov_feature.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

namespace visnav::vision {
namespace {

TEST(FovFeature, CentreIsTheProjectionOfTheSquaresCentre) {
  // A 0.1 m square seen obliquely (turned 50 deg about the vertical), 1.2 m ahead.
  const Eigen::Matrix3d R(Eigen::AngleAxisd(0.87, Eigen::Vector3d::UnitY()));
  const Eigen::Vector3d centre(0.2, -0.15, 1.2);
  auto project = [](const Eigen::Vector3d& p) {
    return Eigen::Vector2d(300 * p.x() / p.z() + 160, 300 * p.y() / p.z() + 120);
  };
  ColourTargetResult t;
  const double h = 0.05;
  const Eigen::Vector3d offsets[4] = {{-h, -h, 0}, {h, -h, 0}, {h, h, 0}, {-h, h, 0}};
  for (int i = 0; i < 4; ++i) t.corners[i] = project(centre + R * offsets[i]);
  const Eigen::Vector2d truth = project(centre);
  EXPECT_LT((colour_target_centre(t) - truth).norm(), 1e-9);
  // Control: the corners' mean is biased by the perspective.
  const Eigen::Vector2d mean = 0.25 * (t.corners[0] + t.corners[1] + t.corners[2] + t.corners[3]);
  EXPECT_GT((mean - truth).norm(), 0.05);
}

}  // namespace
}  // namespace visnav::vision
