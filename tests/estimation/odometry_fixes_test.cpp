#include "visnav/estimation/odometry_fixes.hpp"

#include <gtest/gtest.h>

namespace visnav::estimation {
namespace {

using geometry::Pose2;

TEST(OdometryWithFixes, InvalidUntilTheFirstFixWhichPlacesTheOdometryFrame) {
  OdometryWithFixes f(0.5);
  EXPECT_FALSE(f.update({1.0, 0.0, 0.0}, std::nullopt).valid);
  // The first fix is taken whole: the estimate is the fix.
  const Estimate e = f.update({1.0, 0.0, 0.0}, Pose2{3.0, 2.0, M_PI / 2});
  ASSERT_TRUE(e.valid);
  EXPECT_NEAR(e.pose.x, 3.0, 1e-12);
  EXPECT_NEAR(e.pose.y, 2.0, 1e-12);
  EXPECT_NEAR(e.pose.theta, M_PI / 2, 1e-12);
  // Then the odometry carries it: 1 m forward in the odometry frame is 1 m along +y in the map.
  const Estimate moved = f.update({2.0, 0.0, 0.0}, std::nullopt);
  EXPECT_NEAR(moved.pose.x, 3.0, 1e-12);
  EXPECT_NEAR(moved.pose.y, 3.0, 1e-12);
  EXPECT_EQ(f.fixes(), 1);
}

TEST(OdometryWithFixes, LaterFixesAreBlendedWithTheGain) {
  OdometryWithFixes f(0.25);
  f.update({0.0, 0.0, 0.0}, Pose2{0.0, 0.0, 0.0});
  // Predicted (1, 0, 0); the fix says (1, 0.4, 0.2): a quarter of the way there.
  const Estimate e = f.update({1.0, 0.0, 0.0}, Pose2{1.0, 0.4, 0.2});
  EXPECT_NEAR(e.pose.x, 1.0, 1e-12);
  EXPECT_NEAR(e.pose.y, 0.1, 1e-12);
  EXPECT_NEAR(e.pose.theta, 0.05, 1e-12);
  // Across the +-pi seam the heading moves the short way.
  OdometryWithFixes g(0.5);
  g.update({0.0, 0.0, 0.0}, Pose2{0.0, 0.0, M_PI - 0.1});
  const Estimate h = g.update({0.0, 0.0, 0.0}, Pose2{0.0, 0.0, -M_PI + 0.1});
  EXPECT_NEAR(geometry::wrap_angle(h.pose.theta - M_PI), 0.0, 1e-12);
  EXPECT_EQ(g.fixes(), 2);
}

}  // namespace
}  // namespace visnav::estimation
