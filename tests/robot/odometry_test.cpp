#include "visnav/robot/odometry.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "visnav/core/error.hpp"

using namespace visnav::robot;
using visnav::geometry::integrate_arc;
using visnav::geometry::Pose2;
using visnav::geometry::wrap_angle;

namespace {

// A wheel speed profile that changes every step (turns both ways, reverses).
WheelSpeeds profile(int i) {
  const double t = 0.02 * i;
  return {3.0 + 2.0 * std::sin(0.7 * t), 3.5 + 2.5 * std::cos(0.4 * t)};
}

}  // namespace

TEST(WheelOdometry, NoNoiseEqualsTrueArcIntegration) {
  const DiffDriveParams p;
  const Pose2 start{0.4, -1.0, 2.5};
  WheelOdometry odo(p, start);
  visnav::Rng rng(1);
  Pose2 truth = start;
  for (int i = 0; i < 2000; ++i) {
    odo.update(profile(i), 0.02, rng);
    truth = integrate_arc(truth, to_twist(profile(i), p), 0.02);
  }
  EXPECT_NEAR(odo.pose().x, truth.x, 1e-12);
  EXPECT_NEAR(odo.pose().y, truth.y, 1e-12);
  EXPECT_NEAR(wrap_angle(odo.pose().theta - truth.theta), 0.0, 1e-12);
  EXPECT_GT(odo.distance(), 10.0);  // it did go somewhere
}

TEST(WheelOdometry, LeftSlipDriftsClockwiseAndOverestimatesDistance) {
  // The robot truly drives straight; the slipping left wheel spun more than the ground moved,
  // so the odometry sees the left wheel faster: it believes it turned right (clockwise).
  const DiffDriveParams p;
  OdometryNoise n;
  n.slip_left = 0.05;
  WheelOdometry odo(p, {}, n);
  visnav::Rng rng(1);
  for (int i = 0; i < 100; ++i) odo.update({5.0, 5.0}, 0.02, rng);
  const double true_distance = 5.0 * p.wheel_radius * 2.0;
  EXPECT_LT(odo.pose().theta, -0.01);
  EXPECT_GT(odo.distance(), true_distance);
  // Exactly: encoder left = 5 / 0.95.
  EXPECT_NEAR(odo.pose().theta, p.wheel_radius * (5.0 - 5.0 / 0.95) / p.axle_length * 2.0, 1e-12);

  OdometryNoise r;
  r.slip_right = 0.05;
  WheelOdometry odo_r(p, {}, r);
  for (int i = 0; i < 100; ++i) odo_r.update({5.0, 5.0}, 0.02, rng);
  EXPECT_GT(odo_r.pose().theta, 0.01);  // mirror image
  EXPECT_NEAR(odo_r.pose().theta, -odo.pose().theta, 1e-12);
}

TEST(WheelOdometry, RadiusErrorScalesDistance) {
  const DiffDriveParams p;
  OdometryNoise n;
  n.radius_error = 0.03;
  WheelOdometry odo(p, {}, n);
  visnav::Rng rng(1);
  for (int i = 0; i < 50; ++i) odo.update({4.0, 4.0}, 0.02, rng);
  EXPECT_NEAR(odo.pose().x, 1.03 * 4.0 * p.wheel_radius * 1.0, 1e-12);
  EXPECT_NEAR(odo.pose().theta, 0.0, 1e-15);
}

TEST(WheelOdometry, RandomNoiseIsSeededAndGrowsLikeARandomWalk) {
  const DiffDriveParams p;
  OdometryNoise n;
  n.wheel_speed_sigma = 0.05;
  auto run = [&](std::uint64_t seed) {
    WheelOdometry odo(p, {}, n);
    visnav::Rng rng(seed);
    for (int i = 0; i < 500; ++i) odo.update({5.0, 5.0}, 0.02, rng);
    return odo.pose();
  };
  const Pose2 a = run(5), b = run(5), c = run(6);
  EXPECT_EQ(a.x, b.x);
  EXPECT_EQ(a.theta, b.theta);
  EXPECT_NE(a.theta, c.theta);
  // Heading error std after N steps: sigma * w * r * dt * sqrt(2 N) / l (independent wheels).
  double sum2 = 0.0;
  const int runs = 200;
  for (int s = 0; s < runs; ++s) sum2 += std::pow(run(100 + s).theta, 2);
  const double expected = 0.05 * 5.0 * p.wheel_radius * 0.02 * std::sqrt(2.0 * 500) / p.axle_length;
  const double measured = std::sqrt(sum2 / runs);
  EXPECT_GT(measured, 0.7 * expected);
  EXPECT_LT(measured, 1.3 * expected);
}

TEST(WheelOdometry, ValidatesNoiseAndReset) {
  const DiffDriveParams p;
  OdometryNoise bad;
  bad.slip_left = 1.0;
  EXPECT_THROW(WheelOdometry(p, {}, bad), visnav::Error);
  bad.slip_left = 0.0;
  bad.slip_right = -1.0;
  EXPECT_THROW(WheelOdometry(p, {}, bad), visnav::Error);
  bad.slip_right = -0.05;  // a wheel rolling slightly further than nominal is allowed
  EXPECT_NO_THROW(WheelOdometry(p, {}, bad));
  bad = {};
  bad.wheel_speed_sigma = -0.1;
  EXPECT_THROW(WheelOdometry(p, {}, bad), visnav::Error);
  bad = {};
  bad.radius_error = std::nan("");
  EXPECT_THROW(WheelOdometry(p, {}, bad), visnav::Error);
  WheelOdometry odo(p, {});
  visnav::Rng rng(1);
  EXPECT_THROW(odo.update({1, 1}, -0.1, rng), visnav::Error);
  odo.update({1, 1}, 1.0, rng);
  odo.reset({3, 4, 0.5});
  EXPECT_EQ(odo.pose().x, 3.0);
  EXPECT_EQ(odo.distance(), 0.0);
}
