// Posters as point features: the crossing of a square's diagonals is the image of its centre
// under perspective (the corners' centroid is not, the control case).
#include "visnav/vision/colour_features.hpp"

#include <gtest/gtest.h>

#include "visnav/camera/pinhole.hpp"
#include "visnav/core/error.hpp"

namespace visnav::vision {
namespace {

TEST(DiagonalIntersection, IsTheImageOfTheCentreUnderPerspective) {
  const camera::PinholeCamera cam({250, 250, 159.5, 119.5, 320, 240});
  // A 0.2 m square turned 50 deg about the vertical, 1.5 m away and off-axis.
  const Eigen::Vector3d c(0.3, -0.1, 1.5);
  const Eigen::Vector3d a(0.1 * std::cos(0.87), 0, 0.1 * std::sin(0.87)), b(0, 0.1, 0);
  const std::array<Eigen::Vector2d, 4> corners{cam.project(c - a - b), cam.project(c + a - b),
                                               cam.project(c + a + b), cam.project(c - a + b)};
  const auto centre = diagonal_intersection(corners);
  ASSERT_TRUE(centre);
  EXPECT_LT((*centre - cam.project(c)).norm(), 1e-9);
  const Eigen::Vector2d mean = (corners[0] + corners[1] + corners[2] + corners[3]) / 4;
  EXPECT_GT((mean - cam.project(c)).norm(), 0.05);
  EXPECT_FALSE(diagonal_intersection({{{0, 0}, {1, 0}, {2, 0}, {3, 0}}}));
}

TEST(ColourFeaturesPerception, RejectsBadOptions) {
  EXPECT_THROW(ColourFeaturesPerception({}, 1), Error);
  EXPECT_THROW(ColourFeaturesPerception({ColourTargetOptions{}}, 2), Error);
}

}  // namespace
}  // namespace visnav::vision
