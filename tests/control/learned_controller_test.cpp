#include "visnav/control/learned_controller.hpp"

#include <gtest/gtest.h>

#include "visnav/core/error.hpp"

namespace visnav::control {
namespace {

// A regressor that reports a fixed goal offset.
struct FixedRegressor : GoalRegressor {
  geometry::Pose2 d;
  geometry::Pose2 goal_in_robot(std::span<const Eigen::Vector2d>) const override { return d; }
};

vision::Observation observation(double rotation, bool rotation_ok = true) {
  vision::Observation obs;
  obs.valid = true;
  LearnedServoObservation m;
  m.pixels.assign(8, Eigen::Vector2d(100, 100));
  m.rotation = rotation;
  m.rotation_ok = rotation_ok;
  obs.points = m.pixels;
  obs.payload = m;
  return obs;
}

LearnedController::Options options(std::shared_ptr<FixedRegressor> r) {
  LearnedController::Options o;
  o.regressor = std::move(r);
  o.desired_pixels.assign(8, Eigen::Vector2d(100, 100));
  return o;
}

TEST(PostureLaw, DrivesForwardAndSteersBackToTheLine) {
  PostureGains g;
  // Goal 1 m ahead and 0.2 m to the left: forward, turning left.
  const geometry::Twist2 t = posture_law({1.0, 0.2, 0.0}, g);
  EXPECT_GT(t.v, 0.0);
  EXPECT_GT(t.omega, 0.0);
  // Mirror case.
  const geometry::Twist2 m = posture_law({1.0, -0.2, 0.0}, g);
  EXPECT_NEAR(m.omega, -t.omega, 1e-12);
  // Goal behind (overshoot): backwards.
  EXPECT_LT(posture_law({-0.3, 0.0, 0.0}, g).v, 0.0);
  // Heading limit: a huge lateral offset does not ask for more than max_heading.
  const geometry::Twist2 big = posture_law({0.5, 5.0, 0.0}, g);
  EXPECT_NEAR(big.omega, g.k_heading * geometry::deg2rad(g.max_heading_deg), 1e-9);
}

TEST(LearnedController, AlignsFirstThenServosThenConverges) {
  auto r = std::make_shared<FixedRegressor>();
  r->d = {0.5, 0.0, 0.0};
  LearnedController c(options(r));
  // Turned 10 deg to the left of the goal view: turn right on the spot.
  ControlOutput out = c.step(observation(geometry::deg2rad(10)), {}, 0.0);
  EXPECT_EQ(out.phase, "align");
  EXPECT_EQ(out.twist.v, 0.0);
  EXPECT_LT(out.twist.omega, 0.0);
  out = c.step(observation(geometry::deg2rad(0.5)), {}, 0.05);
  EXPECT_EQ(out.phase, "servo");
  EXPECT_GT(out.twist.v, 0.0);
  r->d = {0.001, 0.0, 0.001};
  for (int i = 0; i < 10; ++i) out = c.step(observation(0.0), {}, 0.1 + i * 0.05);
  EXPECT_EQ(out.phase, "converged");
  EXPECT_EQ(out.status, Status::kConverged);
  EXPECT_EQ(out.twist.v, 0.0);
}

TEST(LearnedController, WithoutPayloadOrInvalidItIsLost) {
  auto r = std::make_shared<FixedRegressor>();
  LearnedController c(options(r));
  vision::Observation no_payload;
  no_payload.valid = true;
  EXPECT_EQ(c.step(no_payload, {}, 0.0).status, Status::kLost);
  vision::Observation invalid = observation(0.0);
  invalid.valid = false;
  EXPECT_EQ(c.step(invalid, {}, 0.0).status, Status::kLost);
}

TEST(LearnedController, BacksUpWhenTheLateralErrorIsTooLargeForTheDistance) {
  auto r = std::make_shared<FixedRegressor>();
  r->d = {0.05, 0.15, 0.0};  // 5 cm to go, 15 cm to the side
  auto o = options(r);
  o.align_first = false;
  LearnedController c(o);
  EXPECT_LT(c.step(observation(0.0), {}, 0.0).twist.v, 0.0);
  r->d = {0.8, 0.15, 0.0};  // far enough again: forward
  EXPECT_GT(c.step(observation(0.0), {}, 0.05).twist.v, 0.0);
}

TEST(LearnedController, RejectsBadOptions) {
  auto o = options(std::make_shared<FixedRegressor>());
  o.regressor = nullptr;
  EXPECT_THROW(LearnedController{o}, Error);
  o = options(std::make_shared<FixedRegressor>());
  o.gains.k_v = -1;
  EXPECT_THROW(LearnedController{o}, Error);
}

}  // namespace
}  // namespace visnav::control
