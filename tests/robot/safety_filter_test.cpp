#include "visnav/robot/safety_filter.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "visnav/core/error.hpp"
#include "visnav/core/rng.hpp"

using namespace visnav::robot;
using visnav::geometry::Twist2;

namespace {

const double kNan = std::numeric_limits<double>::quiet_NaN();
const double kInf = std::numeric_limits<double>::infinity();

void expect_within_limits(const Twist2& t, const SafetyFilter::Options& o) {
  ASSERT_TRUE(std::isfinite(t.v) && std::isfinite(t.omega)) << t.v << " " << t.omega;
  EXPECT_LE(std::abs(t.v), o.max_v);
  EXPECT_LE(std::abs(t.omega), o.max_omega);
  const WheelSpeeds w = to_wheel_speeds(t, o.drive);
  EXPECT_LE(std::abs(w.left), o.drive.max_wheel_speed);
  EXPECT_LE(std::abs(w.right), o.drive.max_wheel_speed);
}

// Runs the filter long enough (fresh observations) for the acceleration ramp to finish.
Twist2 settle(SafetyFilter& f, const Twist2& desired, double& now) {
  Twist2 out;
  for (int i = 0; i < 200; ++i, now += 0.05) out = f.filter(desired, now, now);
  return out;
}

}  // namespace

TEST(SafetyFilter, PassesSmallCommandsUnchanged) {
  SafetyFilter f({});
  double now = 0.0;
  const Twist2 out = settle(f, {0.2, 0.3}, now);
  EXPECT_DOUBLE_EQ(out.v, 0.2);
  EXPECT_DOUBLE_EQ(out.omega, 0.3);
  EXPECT_FALSE(f.watchdog_tripped());
}

TEST(SafetyFilter, SaturationKeepsCurvature) {
  SafetyFilter::Options o;
  SafetyFilter f(o);
  double now = 0.0;
  for (const Twist2 d : {Twist2{2.0, 1.0}, Twist2{0.3, 6.0}, Twist2{-3.0, 2.0}, Twist2{-1.0, -9.0},
                         Twist2{5.0, 0.0}, Twist2{0.0, -7.0}}) {
    f.reset();
    const Twist2 out = settle(f, d, now);
    expect_within_limits(out, o);
    // Same curvature (cross product zero) and direction.
    EXPECT_NEAR(out.v * d.omega - out.omega * d.v, 0.0, 1e-12) << d.v << " " << d.omega;
    EXPECT_GT(out.v * d.v + out.omega * d.omega, 0.0);
    // Saturated: at least one limit is active.
    const WheelSpeeds w = to_wheel_speeds(out, o.drive);
    const bool at_limit =
        std::abs(std::abs(out.v) - o.max_v) < 1e-9 ||
        std::abs(std::abs(out.omega) - o.max_omega) < 1e-9 ||
        std::abs(std::max(std::abs(w.left), std::abs(w.right)) - o.drive.max_wheel_speed) < 1e-9;
    EXPECT_TRUE(at_limit);
  }
}

TEST(SafetyFilter, WheelSpeedLimitBinds) {
  // A drive whose wheels cannot reach max_v: the wheel limit decides.
  SafetyFilter::Options o;
  o.drive.max_wheel_speed = 3.0;  // 0.27 m/s straight
  SafetyFilter f(o);
  double now = 0.0;
  const Twist2 out = settle(f, {0.5, 0.5}, now);
  const WheelSpeeds w = to_wheel_speeds(out, o.drive);
  EXPECT_NEAR(std::max(std::abs(w.left), std::abs(w.right)), 3.0, 1e-9);
  EXPECT_NEAR(out.omega / out.v, 1.0, 1e-12);
}

TEST(SafetyFilter, AccelerationLimits) {
  SafetyFilter::Options o;
  SafetyFilter f(o);
  EXPECT_EQ(f.filter({0.5, 0.0}, 0.0, 0.0).v, 0.0);  // first call: no elapsed time, from rest
  const double dt = 0.1;
  double prev_v = 0.0;
  int steps = 0;
  for (double now = dt; prev_v < 0.5 - 1e-12; now += dt, ++steps) {
    const Twist2 out = f.filter({0.5, 0.0}, now, now);
    EXPECT_LE(out.v - prev_v, o.max_accel_v * dt + 1e-12);
    EXPECT_GE(out.v, prev_v);
    prev_v = out.v;
    ASSERT_LT(steps, 100);
  }
  EXPECT_EQ(steps, 5);  // 0.5 m/s at 1 m/s^2 in 0.1 s steps
  // Omega ramps at 3 rad/s^2 and, while ramping, v and omega move on a straight line.
  f.reset();
  f.filter({}, 0.0, 0.0);
  const Twist2 a = f.filter({0.4, 1.5}, 0.1, 0.1);
  EXPECT_NEAR(a.omega, 0.3, 1e-12);
  EXPECT_NEAR(a.v, 0.4 * 0.3 / 1.5, 1e-12);
  // Time going backwards or a repeated stamp holds the previous output.
  const Twist2 b = f.filter({0.0, 0.0}, 0.05, 0.05);
  EXPECT_EQ(b.v, a.v);
  EXPECT_EQ(b.omega, a.omega);
}

TEST(SafetyFilter, WatchdogTripsAndRecovers) {
  SafetyFilter::Options o;
  SafetyFilter f(o);
  double now = 0.0;
  const Twist2 cruising = settle(f, {0.4, 0.2}, now);
  EXPECT_NEAR(cruising.v, 0.4, 1e-12);
  const double last_obs = now;
  // Within the timeout: still driving.
  Twist2 out = f.filter({0.4, 0.2}, last_obs + 0.4, last_obs);
  EXPECT_FALSE(f.watchdog_tripped());
  EXPECT_NEAR(out.v, 0.4, 1e-12);
  // Stale: zero at once (bypasses the deceleration limit on purpose).
  out = f.filter({0.4, 0.2}, last_obs + 0.6, last_obs);
  EXPECT_TRUE(f.watchdog_tripped());
  EXPECT_EQ(out.v, 0.0);
  EXPECT_EQ(out.omega, 0.0);
  // Never observed, NaN times.
  EXPECT_EQ(f.filter({0.4, 0.2}, last_obs + 0.7, kNan).v, 0.0);
  EXPECT_TRUE(f.watchdog_tripped());
  EXPECT_EQ(f.filter({0.4, 0.2}, kNan, last_obs).v, 0.0);
  // Fresh observation again: recovers, ramping up from zero.
  out = f.filter({0.4, 0.2}, last_obs + 0.8, last_obs + 0.8);
  EXPECT_FALSE(f.watchdog_tripped());
  EXPECT_GT(out.v, 0.0);
  EXPECT_LE(out.v, o.max_accel_v * 0.1 + 1e-12);
  now = last_obs + 0.8;
  EXPECT_NEAR(settle(f, {0.4, 0.2}, now).v, 0.4, 1e-12);
}

TEST(SafetyFilter, NonFiniteCommandsBecomeZero) {
  SafetyFilter f({});
  double now = 0.0;
  settle(f, {0.3, 0.0}, now);
  for (const Twist2 bad : {Twist2{kNan, 0.0}, Twist2{0.1, kInf}, Twist2{-kInf, kNan}}) {
    const Twist2 out = settle(f, bad, now);
    EXPECT_EQ(out.v, 0.0);
    EXPECT_EQ(out.omega, 0.0);
    settle(f, {0.3, 0.0}, now);
  }
}

TEST(SafetyFilter, FuzzOutputAlwaysWithinLimits) {
  visnav::Rng rng(99);
  SafetyFilter::Options o;
  o.drive.max_wheel_speed = 4.0;  // make the wheel speed and wheel acceleration limits bind
  o.drive.max_wheel_accel = 8.0;
  SafetyFilter f(o);
  auto wild = [&]() {
    switch (rng.index(8)) {
      case 0:
        return kNan;
      case 1:
        return kInf;
      case 2:
        return -kInf;
      case 3:
        return rng.uniform(-1, 1) * 1e300;
      case 4:
        return rng.uniform(-1, 1) * 1e-300;
      default:
        return rng.uniform(-3, 3);
    }
  };
  double now = 0.0, prev_time = 0.0;
  Twist2 prev{};
  bool prev_fresh = false;
  for (int i = 0; i < 20000; ++i) {
    const double step = rng.index(20) == 0 ? -0.05 : rng.uniform(0.0, 0.1);
    now += step;
    const double stamp = rng.index(10) == 0 ? kNan : now - rng.uniform(0.0, 0.7);
    const Twist2 out = f.filter({wild(), wild()}, now, stamp);
    expect_within_limits(out, o);
    const double dt = now - prev_time;
    if (!f.watchdog_tripped() && prev_fresh && i > 0) {
      const double lim_v = dt > 0 ? o.max_accel_v * dt : 0.0;
      const double lim_w = dt > 0 ? o.max_accel_omega * dt : 0.0;
      EXPECT_LE(std::abs(out.v - prev.v), lim_v + 1e-12) << i;
      EXPECT_LE(std::abs(out.omega - prev.omega), lim_w + 1e-12) << i;
      const WheelSpeeds a = to_wheel_speeds(out, o.drive), b = to_wheel_speeds(prev, o.drive);
      const double lim_wheel = dt > 0 ? o.drive.max_wheel_accel * dt : 0.0;
      EXPECT_LE(std::abs(a.left - b.left), lim_wheel + 1e-9) << i;
      EXPECT_LE(std::abs(a.right - b.right), lim_wheel + 1e-9) << i;
    }
    if (f.watchdog_tripped()) {
      EXPECT_EQ(out.v, 0.0);
    }
    prev = out;
    prev_time = now;
    prev_fresh = true;
    if (::testing::Test::HasFailure()) break;  // one bad case is enough to report
  }
}

TEST(SafetyFilter, RejectsBadOptions) {
  SafetyFilter::Options o;
  o.max_v = 0.0;
  EXPECT_THROW(SafetyFilter{o}, visnav::Error);
  o = {};
  o.watchdog_timeout_s = kNan;
  EXPECT_THROW(SafetyFilter{o}, visnav::Error);
  o = {};
  o.drive.wheel_radius = -1.0;
  EXPECT_THROW(SafetyFilter{o}, visnav::Error);
}
