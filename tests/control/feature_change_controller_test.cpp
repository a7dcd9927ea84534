#include "visnav/control/feature_change_controller.hpp"

#include <gtest/gtest.h>

#include "visnav/core/error.hpp"

namespace visnav::control {
namespace {

// A regressor that reports a fixed posture change.
struct FixedChange : FeatureChangeRegressor {
  geometry::Pose2 d;
  geometry::Pose2 posture_change(std::span<const Eigen::Vector2d>,
                                 std::span<const Eigen::Vector2d>) const override {
    return d;
  }
};

vision::Observation seen(double u) {
  vision::Observation obs;
  obs.valid = true;
  obs.points.assign(8, Eigen::Vector2d(u, 100));
  return obs;
}

FeatureChangeController::Options options(std::shared_ptr<FixedChange> r) {
  FeatureChangeController::Options o;
  o.regressor = std::move(r);
  o.desired_pixels.assign(8, Eigen::Vector2d(100, 100));
  return o;
}

TEST(FeatureChangeCommand, IsTheGainTimesTheChangeSaturatedWithoutLateral) {
  FeatureChangeGains g;  // k_v 0.5, k_omega 1, limits 0.3 m/s, 0.8 rad/s
  const geometry::Twist2 small = feature_change_command({0.2, 0.3, -0.1}, g);
  EXPECT_DOUBLE_EQ(small.v, 0.1);  // dy is not a unicycle's motion: only dx, dtheta count
  EXPECT_DOUBLE_EQ(small.omega, -0.1);
  // 1.2 m ahead: 0.6 m/s, scaled to 0.3 with omega in proportion.
  const geometry::Twist2 big = feature_change_command({1.2, 0.0, 0.2}, g);
  EXPECT_DOUBLE_EQ(big.v, 0.3);
  EXPECT_DOUBLE_EQ(big.omega, 0.1);
  const geometry::Twist2 turn = feature_change_command({0.0, 0.0, -2.0}, g);
  EXPECT_DOUBLE_EQ(turn.omega, -0.8);
  g.k_v = 0;
  EXPECT_THROW(g.validate(), Error);
}

TEST(FeatureChangeController, CommandsTheNetworksOutputStopsWhenLost) {
  auto r = std::make_shared<FixedChange>();
  r->d = {0.4, 0.0, 0.1};
  FeatureChangeController c(options(r));
  const ControlOutput out = c.step(seen(140), {}, 0.0);
  EXPECT_EQ(out.status, Status::kRunning);
  EXPECT_DOUBLE_EQ(out.twist.v, 0.2);
  EXPECT_DOUBLE_EQ(out.twist.omega, 0.1);
  vision::Observation lost;
  const ControlOutput l = c.step(lost, {}, 0.05);
  EXPECT_EQ(l.status, Status::kLost);
  EXPECT_EQ(l.twist.v, 0.0);
  EXPECT_EQ(l.twist.omega, 0.0);
}

TEST(FeatureChangeController, ConvergesOnTheImageAndFailsWhenStalled) {
  auto r = std::make_shared<FixedChange>();
  r->d = {0.1, 0.0, 0.0};
  FeatureChangeController::Options o = options(r);
  o.convergence_frames = 3;
  FeatureChangeController c(o);
  // At the desired points (0 px): converged on the third frame, and stopped.
  EXPECT_EQ(c.step(seen(100), {}, 0.0).status, Status::kRunning);
  EXPECT_EQ(c.step(seen(100), {}, 0.05).status, Status::kRunning);
  const ControlOutput done = c.step(seen(100), {}, 0.1);
  EXPECT_EQ(done.status, Status::kConverged);
  EXPECT_EQ(done.twist.v, 0.0);
  // An error that stays at 20 px: running until stall_time_s (3 s) has passed, then failed.
  FeatureChangeController s(o);
  EXPECT_EQ(s.step(seen(120), {}, 0.0).status, Status::kRunning);
  EXPECT_EQ(s.step(seen(120), {}, 2.9).status, Status::kRunning);
  const ControlOutput stalled = s.step(seen(120), {}, 3.1);
  EXPECT_EQ(stalled.status, Status::kFailed);
  EXPECT_EQ(stalled.phase, "stalled");
  EXPECT_EQ(stalled.twist.v, 0.0);
}

}  // namespace
}  // namespace visnav::control
