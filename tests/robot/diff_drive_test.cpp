#include "visnav/robot/diff_drive.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "visnav/core/error.hpp"
#include "visnav/core/rng.hpp"

using namespace visnav::robot;
using visnav::geometry::integrate_arc;
using visnav::geometry::Pose2;
using visnav::geometry::Twist2;

TEST(DiffDrive, WheelMappingRoundTrip) {
  visnav::Rng rng(3);
  const DiffDriveParams p;
  for (int i = 0; i < 1000; ++i) {
    const Twist2 t{rng.uniform(-2, 2), rng.uniform(-5, 5)};
    const Twist2 back = to_twist(to_wheel_speeds(t, p), p);
    EXPECT_NEAR(back.v, t.v, 1e-12);
    EXPECT_NEAR(back.omega, t.omega, 1e-12);
    const WheelSpeeds w{rng.uniform(-10, 10), rng.uniform(-10, 10)};
    const WheelSpeeds wb = to_wheel_speeds(to_twist(w, p), p);
    EXPECT_NEAR(wb.left, w.left, 1e-12);
    EXPECT_NEAR(wb.right, w.right, 1e-12);
  }
}

TEST(DiffDrive, MappingUsesTheWheelRadius) {
  // Hand-derived: both wheels at 1 rad/s roll r m/s; right only: omega = r / l (turn left).
  DiffDriveParams p;
  p.wheel_radius = 0.1;
  p.axle_length = 0.5;
  const Twist2 fwd = to_twist({1.0, 1.0}, p);
  EXPECT_DOUBLE_EQ(fwd.v, 0.1);
  EXPECT_DOUBLE_EQ(fwd.omega, 0.0);
  const Twist2 right_only = to_twist({0.0, 1.0}, p);
  EXPECT_DOUBLE_EQ(right_only.v, 0.05);
  EXPECT_DOUBLE_EQ(right_only.omega, 0.2);
  // Spinning in place: wheels opposite, the wheel contact points travel omega * l / 2.
  const WheelSpeeds spin = to_wheel_speeds({0.0, 1.0}, p);
  EXPECT_DOUBLE_EQ(spin.right, 2.5);
  EXPECT_DOUBLE_EQ(spin.left, -2.5);
}

TEST(DiffDrive, ValidateRejectsBadParams) {
  EXPECT_NO_THROW(DiffDriveParams{}.validate());
  for (int field = 0; field < 4; ++field) {
    for (double bad : {0.0, -1.0, std::numeric_limits<double>::quiet_NaN(),
                       std::numeric_limits<double>::infinity()}) {
      DiffDriveParams p;
      double* f[] = {&p.wheel_radius, &p.axle_length, &p.max_wheel_speed, &p.max_wheel_accel};
      *f[field] = bad;
      EXPECT_THROW(p.validate(), visnav::Error) << field << " " << bad;
    }
  }
}

TEST(DiffDrive, SaturateWheelsKeepsRatioAndLimit) {
  visnav::Rng rng(4);
  const double inf = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 5000; ++i) {
    const double scale = std::pow(10.0, rng.uniform(-3, 300 / 10.0));
    const WheelSpeeds w{rng.uniform(-1, 1) * scale, rng.uniform(-1, 1) * scale};
    const WheelSpeeds s = saturate_wheels(w, 10.0);
    EXPECT_LE(std::abs(s.left), 10.0);
    EXPECT_LE(std::abs(s.right), 10.0);
    if (std::max(std::abs(w.left), std::abs(w.right)) <= 10.0) {
      EXPECT_EQ(s.left, w.left);
      EXPECT_EQ(s.right, w.right);
    } else {
      // Same ratio (cross product zero) and same direction, one wheel at the limit.
      EXPECT_NEAR(s.left * w.right - s.right * w.left, 0.0, 1e-9 * std::abs(w.left * 10.0) + 1e-12);
      EXPECT_GE(s.left * w.left + s.right * w.right, 0.0);
      EXPECT_NEAR(std::max(std::abs(s.left), std::abs(s.right)), 10.0, 1e-9);
    }
  }
  for (const WheelSpeeds bad :
       {WheelSpeeds{std::nan(""), 1.0}, WheelSpeeds{1.0, inf}, WheelSpeeds{-inf, inf}}) {
    const WheelSpeeds s = saturate_wheels(bad, 10.0);
    EXPECT_EQ(s.left, 0.0);
    EXPECT_EQ(s.right, 0.0);
  }
}

TEST(DiffDrive, WheelAccelerationLimit) {
  const WheelSpeeds prev{1.0, 2.0};
  // Small change: reached at once.
  WheelSpeeds a = limit_wheel_accel({1.1, 2.05}, prev, 20.0, 0.01);
  EXPECT_DOUBLE_EQ(a.left, 1.1);
  EXPECT_DOUBLE_EQ(a.right, 2.05);
  // Large change: the right wheel (further to go) moves max_accel * dt, left in proportion.
  a = limit_wheel_accel({3.0, 10.0}, prev, 20.0, 0.1);
  EXPECT_NEAR(a.right, 4.0, 1e-12);
  EXPECT_NEAR(a.left, 1.0 + 2.0 * 2.0 / 8.0, 1e-12);
  // Repeated steps converge to the target and never exceed the per-step limit.
  WheelSpeeds w = prev;
  for (int i = 0; i < 100; ++i) {
    const WheelSpeeds n = limit_wheel_accel({-7.0, 5.0}, w, 20.0, 0.02);
    EXPECT_LE(std::abs(n.left - w.left), 20.0 * 0.02 + 1e-12);
    EXPECT_LE(std::abs(n.right - w.right), 20.0 * 0.02 + 1e-12);
    w = n;
  }
  EXPECT_DOUBLE_EQ(w.left, -7.0);
  EXPECT_DOUBLE_EQ(w.right, 5.0);
  // dt <= 0 holds; NaN target means braking towards zero.
  a = limit_wheel_accel({5.0, 5.0}, prev, 20.0, 0.0);
  EXPECT_EQ(a.left, prev.left);
  a = limit_wheel_accel({std::nan(""), 5.0}, prev, 20.0, 1.0);
  EXPECT_EQ(a.left, 0.0);
  EXPECT_EQ(a.right, 0.0);
}

TEST(Kinematics, Invariants) {
  const DiffDriveParams p;
  const Pose2 s{1.0, -0.5, 0.8};
  // Pure rotation (wheels opposite) keeps the position.
  const Pose2 r = integrate_arc(s, to_twist({-3.0, 3.0}, p), 0.7);
  EXPECT_NEAR(r.x, s.x, 1e-12);
  EXPECT_NEAR(r.y, s.y, 1e-12);
  EXPECT_GT(std::abs(visnav::geometry::wrap_angle(r.theta - s.theta)), 0.1);
  // Straight motion (equal wheels) keeps the heading and moves along it.
  const Pose2 f = integrate_arc(s, to_twist({4.0, 4.0}, p), 0.5);
  EXPECT_NEAR(f.theta, s.theta, 1e-12);
  const double d = 4.0 * p.wheel_radius * 0.5;
  EXPECT_NEAR(f.x, s.x + d * std::cos(s.theta), 1e-12);
  EXPECT_NEAR(f.y, s.y + d * std::sin(s.theta), 1e-12);
  // An arc stays on the circle of radius v / omega around the instantaneous centre.
  const Twist2 t = to_twist({2.0, 5.0}, p);
  const double R = t.v / t.omega;
  // Hand check: R = (l / 2) (wR + wL) / (wR - wL).
  EXPECT_NEAR(R, p.axle_length / 2.0 * 7.0 / 3.0, 1e-12);
  const Eigen::Vector2d centre(s.x - R * std::sin(s.theta), s.y + R * std::cos(s.theta));
  for (double time : {0.1, 0.5, 1.3, 4.0}) {
    const Pose2 q = integrate_arc(s, t, time);
    EXPECT_NEAR((q.translation() - centre).norm(), R, 1e-12);
    EXPECT_NEAR(visnav::geometry::wrap_angle(q.theta - s.theta - t.omega * time), 0.0, 1e-12);
  }
}
