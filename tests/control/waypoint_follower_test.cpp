// Pure pursuit along waypoints: closed loops on an exactly integrated unicycle, with the
// saturations, the arrival and the input checks.
#include "visnav/control/waypoint_follower.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "visnav/core/error.hpp"
#include "visnav/geometry/pose2.hpp"

namespace visnav::control {
namespace {

using geometry::Pose2;

struct Drive {
  Pose2 final;
  double max_v = 0.0, max_omega = 0.0, max_offset_m = 0.0, time = 0.0;
  Status status = Status::kRunning;
};

// Distance of p to the polyline.
double offset(const std::vector<Eigen::Vector2d>& w, const Eigen::Vector2d& p) {
  double best = 1e9;
  for (std::size_t i = 1; i < w.size(); ++i) {
    const Eigen::Vector2d ab = w[i] - w[i - 1];
    const double u = std::clamp((p - w[i - 1]).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
    best = std::min(best, (w[i - 1] + u * ab - p).norm());
  }
  return best;
}

Drive drive(WaypointFollower& f, Pose2 pose, double dt = 0.05, double max_time = 200.0) {
  Drive d;
  estimation::Estimate e;
  e.valid = true;
  for (double t = 0; t < max_time; t += dt) {
    e.pose = pose;
    const ControlOutput out = f.step({}, e, t);
    d.status = out.status;
    if (out.status != Status::kRunning) break;
    d.max_v = std::max(d.max_v, std::abs(out.twist.v));
    d.max_omega = std::max(d.max_omega, std::abs(out.twist.omega));
    pose = geometry::integrate_arc(pose, out.twist, dt);
    d.max_offset_m = std::max(d.max_offset_m, offset(f.waypoints(), pose.translation()));
    d.time = t;
  }
  d.final = pose;
  return d;
}

std::vector<Eigen::Vector2d> sine_route(double length, double amplitude) {
  std::vector<Eigen::Vector2d> w;
  for (double x = 0; x <= length + 1e-9; x += 0.5)
    w.emplace_back(x, amplitude * std::sin(2 * M_PI * x / 20.0));
  return w;
}

TEST(WaypointFollower, FollowsAWindingRouteWithinBoundsAndArrives) {
  WaypointFollower::Options o;
  WaypointFollower f(sine_route(30, 2.0), o);
  const Drive d = drive(f, {0.0, 0.0, std::atan(2.0 * 2 * M_PI / 20.0)});
  EXPECT_EQ(d.status, Status::kConverged);
  EXPECT_LT((d.final.translation() - f.waypoints().back()).norm(), o.goal_tolerance_m + 1e-9);
  EXPECT_LE(d.max_v, o.max_v + 1e-12);
  EXPECT_LE(d.max_omega, o.max_omega + 1e-12);
  // Pure pursuit cuts corners by about L^2 kappa / 8; kappa <= 0.8 here, L = 0.8: ~6 cm.
  EXPECT_LT(d.max_offset_m, 0.1);
  EXPECT_NEAR(f.progress_m(), f.length_m(), o.lookahead_m);
  // Roughly at full speed: 33 m of path at 0.4 m/s.
  EXPECT_LT(d.time, 1.3 * f.length_m() / o.max_v);
}

TEST(WaypointFollower, RecoversFromAnOffsetAndAWrongHeading) {
  WaypointFollower::Options o;
  WaypointFollower f({{0, 0}, {10, 0}}, o);
  // 1 m beside the line and facing backwards: turns on the spot, then rejoins the line.
  const Drive d = drive(f, {0.5, 1.0, M_PI});
  EXPECT_EQ(d.status, Status::kConverged);
  EXPECT_NEAR(d.final.x, 10.0, o.goal_tolerance_m);
  EXPECT_NEAR(d.final.y, 0.0, o.goal_tolerance_m);
}

TEST(WaypointFollower, ControlCaseAStraightLineNeedsNoTurning) {
  WaypointFollower f({{0, 0}, {5, 0}}, {});
  estimation::Estimate e;
  e.pose = {1.0, 0.0, 0.0};
  const ControlOutput out = f.step({}, e, 0.0);
  EXPECT_EQ(out.phase, "follow");
  EXPECT_DOUBLE_EQ(out.twist.omega, 0.0);
  EXPECT_DOUBLE_EQ(out.twist.v, 0.4);
  // Left of the line the robot steers right (negative omega), by kappa = 2 y_L / L^2.
  e.pose = {1.0, 0.3, 0.0};
  const ControlOutput right = f.step({}, e, 0.0);
  EXPECT_LT(right.twist.omega, 0.0);
}

TEST(WaypointFollower, RejectsBadInput) {
  EXPECT_THROW(WaypointFollower({{0, 0}}, {}), Error);
  EXPECT_THROW(WaypointFollower({{0, 0}, {0, 0}}, {}), Error);
  EXPECT_THROW(WaypointFollower({{0, 0}, {NAN, 0}}, {}), Error);
  WaypointFollower::Options o;
  o.lookahead_m = 0.0;
  EXPECT_THROW(WaypointFollower({{0, 0}, {1, 0}}, o), Error);
}

}  // namespace
}  // namespace visnav::control
