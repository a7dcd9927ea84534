#include "visnav/sim/simulated_robot.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "visnav/core/error.hpp"

using namespace visnav::robot;
using visnav::geometry::integrate_arc;
using visnav::geometry::Pose2;
using visnav::geometry::Twist2;
using visnav::geometry::wrap_angle;
using visnav::sim::SimulatedRobot;

namespace {

void expect_pose_near(const Pose2& a, const Pose2& b, double tol) {
  EXPECT_NEAR(a.x, b.x, tol);
  EXPECT_NEAR(a.y, b.y, tol);
  EXPECT_NEAR(wrap_angle(a.theta - b.theta), 0.0, tol);
}

}  // namespace

TEST(SimulatedRobot, NoiselessTrackingMatchesArcAndOdometry) {
  const DiffDriveParams p;
  const Pose2 start{1.0, 2.0, -0.4};
  SimulatedRobot robot(p, start);
  const Twist2 cmd{0.3, 0.5};  // wheels ~2.97 and 3.7 rad/s: within limits
  robot.command(cmd);
  // Ramp up: at most max_wheel_accel * dt per step, then the set-point is reached.
  const double dt = 0.02;
  WheelSpeeds prev{};
  int steps = 0;
  while (std::abs(robot.actual_twist().v - cmd.v) > 1e-12 && steps < 1000) {
    robot.step(dt);
    EXPECT_LE(std::abs(robot.wheel_speeds().left - prev.left), p.max_wheel_accel * dt + 1e-12);
    EXPECT_LE(std::abs(robot.wheel_speeds().right - prev.right), p.max_wheel_accel * dt + 1e-12);
    prev = robot.wheel_speeds();
    ++steps;
  }
  EXPECT_GT(steps, 1);  // the acceleration limit did act
  EXPECT_LT(steps, 20);
  // At speed, each step is exactly the arc of the command.
  const Pose2 before = robot.true_pose();
  for (int i = 0; i < 100; ++i) robot.step(dt);
  expect_pose_near(robot.true_pose(), integrate_arc(before, cmd, 100 * dt), 1e-9);
  EXPECT_NEAR(robot.actual_twist().omega, cmd.omega, 1e-12);
  // Without noise the odometry is the truth.
  expect_pose_near(robot.odometry(), robot.true_pose(), 1e-12);
  EXPECT_NEAR(robot.time(), (steps + 100) * dt, 1e-9);
}

TEST(SimulatedRobot, SaturatesWheelsKeepingCurvature) {
  const DiffDriveParams p;
  SimulatedRobot robot(p, {});
  const Twist2 cmd{5.0, 4.0};  // far beyond the 10 rad/s wheels
  robot.command(cmd);
  for (int i = 0; i < 200; ++i) {
    robot.step(0.01);
    EXPECT_LE(std::abs(robot.wheel_speeds().left), p.max_wheel_speed);
    EXPECT_LE(std::abs(robot.wheel_speeds().right), p.max_wheel_speed);
  }
  const Twist2 t = robot.actual_twist();
  EXPECT_NEAR(t.omega / t.v, cmd.omega / cmd.v, 1e-12);
  EXPECT_NEAR(std::max(std::abs(robot.wheel_speeds().left), std::abs(robot.wheel_speeds().right)),
              p.max_wheel_speed, 1e-12);
  EXPECT_EQ(robot.commanded_wheel_speeds().right, to_wheel_speeds(cmd, p).right);
}

TEST(SimulatedRobot, StopDeceleratesAndHolds) {
  const DiffDriveParams p;
  SimulatedRobot robot(p, {});
  robot.command({0.5, 0.0});
  for (int i = 0; i < 100; ++i) robot.step(0.02);
  robot.stop();
  int steps = 0;
  while (robot.wheel_speeds().left != 0.0 && steps < 1000) {
    const double before = robot.wheel_speeds().left;
    robot.step(0.02);
    EXPECT_GE(before - robot.wheel_speeds().left, 0.0);
    EXPECT_LE(before - robot.wheel_speeds().left, p.max_wheel_accel * 0.02 + 1e-12);
    ++steps;
  }
  EXPECT_EQ(steps,
            static_cast<int>(std::ceil((0.5 / p.wheel_radius) / (p.max_wheel_accel * 0.02))));
  const Pose2 stopped = robot.true_pose();
  for (int i = 0; i < 10; ++i) robot.step(0.1);
  expect_pose_near(robot.true_pose(), stopped, 0.0);
  // A NaN command is a stop as well.
  robot.command({0.2, 0.0});
  robot.step(0.1);
  robot.command({std::numeric_limits<double>::quiet_NaN(), 0.0});
  EXPECT_EQ(robot.commanded_wheel_speeds().left, 0.0);
}

TEST(SimulatedRobot, PureRotationKeepsPosition) {
  SimulatedRobot robot({}, {0.5, 0.5, 0.0});
  robot.command({0.0, 1.0});
  for (int i = 0; i < 300; ++i) robot.step(0.01);
  EXPECT_NEAR(robot.true_pose().x, 0.5, 1e-12);
  EXPECT_NEAR(robot.true_pose().y, 0.5, 1e-12);
  EXPECT_GT(std::abs(robot.true_pose().theta), 2.0);
}

TEST(SimulatedRobot, LeftSlipCurvesTheTruthLeftWhileOdometryGoesStraight) {
  OdometryNoise n;
  n.slip_left = 0.1;
  SimulatedRobot robot({}, {}, n);
  robot.command({0.3, 0.0});
  for (int i = 0; i < 200; ++i) robot.step(0.02);
  // The slipping left wheel moves the ground less: the true robot turns left, the encoders
  // (which see the wheels turn equally) report a straight line.
  EXPECT_GT(robot.true_pose().theta, 0.05);
  EXPECT_GT(robot.true_pose().y, 0.0);
  EXPECT_NEAR(robot.odometry().theta, 0.0, 1e-12);
  EXPECT_NEAR(robot.odometry().y, 0.0, 1e-12);
  EXPECT_GT(robot.odometry().x, robot.true_pose().x);
}

TEST(SimulatedRobot, NoisyOdometryIsSeededAndDrifts) {
  OdometryNoise n;
  n.wheel_speed_sigma = 0.05;
  auto run = [&](std::uint64_t seed) {
    SimulatedRobot robot({}, {}, n, visnav::Rng(seed));
    robot.command({0.3, 0.2});
    for (int i = 0; i < 300; ++i) robot.step(0.02);
    return robot;
  };
  const SimulatedRobot a = run(3), b = run(3), c = run(4);
  EXPECT_EQ(a.odometry().x, b.odometry().x);
  EXPECT_EQ(a.odometry().theta, b.odometry().theta);
  EXPECT_NE(a.odometry().theta, c.odometry().theta);
  // The truth is unaffected by encoder noise; the odometry is off, but not wildly.
  expect_pose_near(a.true_pose(), c.true_pose(), 1e-12);
  const double err = visnav::geometry::position_distance(a.odometry(), a.true_pose());
  EXPECT_GT(err, 0.0);
  EXPECT_LT(err, 0.2);
}

TEST(SimulatedRobot, WorksThroughTheRobotInterfaceAndResets) {
  SimulatedRobot sim({}, {});
  Robot& robot = sim;
  robot.command({0.2, 0.0});
  for (int i = 0; i < 50; ++i) sim.step(0.02);
  EXPECT_GT(robot.odometry().x, 0.0);
  EXPECT_NEAR(sim.distance_travelled(), sim.true_pose().x, 1e-12);
  sim.reset({3.0, -1.0, 1.0});
  EXPECT_EQ(sim.true_pose().x, 3.0);
  EXPECT_EQ(robot.odometry().y, -1.0);
  EXPECT_EQ(sim.wheel_speeds().left, 0.0);
  EXPECT_EQ(sim.time(), 0.0);
  EXPECT_THROW(sim.step(-0.1), visnav::Error);
  EXPECT_THROW(sim.step(std::numeric_limits<double>::infinity()), visnav::Error);
  DiffDriveParams bad;
  bad.axle_length = 0.0;
  EXPECT_THROW(SimulatedRobot(bad, {}), visnav::Error);
}
