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
  r->d = {0.8, 0.15, 0.0};  // not yet far enough back (6 x 0.15 + 0.1 m): still backing up
  EXPECT_LT(c.step(observation(0.0), {}, 0.05).twist.v, 0.0);
  r->d = {1.1, 0.15, 0.0};  // far enough again: forward
  EXPECT_GT(c.step(observation(0.0), {}, 0.1).twist.v, 0.0);
}

// Points at u 200..u_max of a 320 px image (f 300, cx 159.5), the right margin from u 294.
vision::Observation right_side_view(double u_max, double rotation) {
  vision::Observation obs = observation(rotation);
  auto m = *obs.payload_as<LearnedServoObservation>();
  for (std::size_t i = 0; i < m.pixels.size(); ++i)
    m.pixels[i].x() = 200.0 + (u_max - 200.0) * static_cast<double>(i) / 7.0;
  obs.points = m.pixels;
  obs.payload = m;
  return obs;
}

LearnedController::Options guarded(std::shared_ptr<FixedRegressor> r) {
  auto o = options(std::move(r));
  o.image_width_px = 320;
  o.focal_px = 300;
  o.principal_px = 159.5;
  o.border_margin_px = 25;
  return o;
}

TEST(LearnedController, ViewWindowLimitsTheTurnThatPushesTheTargetOut) {
  auto r = std::make_shared<FixedRegressor>();
  r->d = {0.8, 0.3, 0.0};  // the law turns left, which moves the image to the right
  auto o = guarded(r);
  o.align_first = false;
  // Left turn until the rightmost point (u 280) reaches the margin: atan(134.5/300) - atan(120.5/300).
  const double room = std::atan(134.5 / 300.0) - std::atan(120.5 / 300.0);
  const double omega = LearnedController(o).step(right_side_view(280, 0.0), {}, 0.0).twist.omega;
  EXPECT_GT(omega, 0.0);
  EXPECT_LE(omega, o.gains.k_heading * room + 1e-9);
  // The control: without the window the law asks for much more (the guard alone does not act
  // before a point is in the margin).
  o.view_window = false;
  EXPECT_GT(LearnedController(o).step(right_side_view(280, 0.0), {}, 0.0).twist.omega,
            3.0 * o.gains.k_heading * room);
}

TEST(LearnedController, AlignStopsWhereTheViewEnds) {
  auto r = std::make_shared<FixedRegressor>();
  r->d = {0.8, 0.0, 0.0};
  auto o = guarded(r);
  // Turned 10 deg right of the goal view (align turns left), the target 1.4 deg from the right
  // margin: the align turn is within the 2 deg tolerance, so the servo starts.
  EXPECT_EQ(LearnedController(o).step(right_side_view(285, geometry::deg2rad(-10)), {}, 0.0).phase,
            "servo");
  // With more room it aligns, by at most that room.
  const double room = std::atan(134.5 / 300.0) - std::atan(40.5 / 300.0);
  const ControlOutput out =
      LearnedController(o).step(right_side_view(200, geometry::deg2rad(-10)), {}, 0.0);
  EXPECT_EQ(out.phase, "align");
  EXPECT_NEAR(out.twist.omega, o.align_gain * std::min(room, geometry::deg2rad(10)), 1e-9);
  o.view_window = false;
  EXPECT_EQ(LearnedController(o).step(right_side_view(285, geometry::deg2rad(-10)), {}, 0.0).phase,
            "align");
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
