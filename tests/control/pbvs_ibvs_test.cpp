// PBVS then IBVS on the colour square, kinematically (ideal projections, exact arcs, the true
// pose as the estimate): from a lateral offset where the plain IBVS law stalls it reaches the
// goal, handing over inside the dead zone; beside the goal, where the switched laws cannot close
// the last decimetres inside the FOV, it backs away once and then converges.
#include "visnav/control/pbvs_ibvs.hpp"

#include <gtest/gtest.h>

#include "visnav/core/error.hpp"
#include "visnav/geometry/se3.hpp"

namespace visnav::control {
namespace {

using geometry::Pose2;

struct Square {
  camera::PinholeCamera cam{camera::Intrinsics{300, 300, 159.5, 119.5, 320, 240}};
  // Level camera 0.1 m ahead of the wheel axis, 0.3 m up; the square 0.8 m ahead of it at the
  // goal (0, 0, 0), centre at the camera's height.
  Eigen::Isometry3d mount = geometry::make_isometry(geometry::body_R_optical(), {0.1, 0.0, 0.3});
  std::vector<Eigen::Vector3d> corners{
      {0.9, 0.1, 0.4}, {0.9, -0.1, 0.4}, {0.9, -0.1, 0.2}, {0.9, 0.1, 0.2}};  // TL, TR, BR, BL
};

vision::Observation observe(const Square& sq, const Pose2& pose) {
  vision::Observation obs;
  const Eigen::Isometry3d c_T_w = (geometry::to_isometry(pose) * sq.mount).inverse();
  for (const auto& p : sq.corners) {
    const Eigen::Vector3d c = c_T_w * p;
    const auto px = sq.cam.project_if_visible(c);
    if (!px || !sq.cam.in_image(*px)) return {};
    obs.points.push_back(*px);
    obs.depths.push_back(c.z());
  }
  obs.valid = true;
  return obs;
}

PbvsThenIbvsController::Options options(const Square& sq) {
  PbvsThenIbvsController::Options o;
  o.pbvs.robot_T_camera = {0.1, 0.0, 0.0};
  o.pbvs.half_fov_rad = geometry::deg2rad(24);
  o.pbvs.switch_threshold_rad = geometry::deg2rad(18);
  o.pbvs.dead_zone_m = 0.05;
  o.pbvs.max_v = 0.4;
  o.pbvs.max_omega = 1.0;
  o.ibvs.camera = sq.cam;
  o.ibvs.robot_T_camera = sq.mount;
  o.ibvs.desired_pixels = observe(sq, {}).points;
  o.ibvs.desired_depth_m = 0.8;
  o.ibvs.depth = IbvsController::Depth::kMeasured;
  o.ibvs.gain = AdaptiveGain::constant(0.8);
  return o;
}

struct Outcome {
  Pose2 pose;
  Status status = Status::kRunning;
  double handover_rho = -1;
  int steps = 0;
};

template <class C>
Outcome simulate(const Square& sq, C& ctl, Pose2 pose, int max_steps = 2400, double dt = 0.05) {
  Outcome r;
  estimation::Estimate e;
  e.valid = true;
  for (const auto& p : sq.corners) e.landmarks.push_back(p.head<2>());
  bool handed = false;
  for (int k = 0; k < max_steps; ++k) {
    e.pose = pose;
    const ControlOutput out = ctl.step(observe(sq, pose), e, k * dt);
    r.steps = k;
    if constexpr (std::is_same_v<C, PbvsThenIbvsController>) {
      if (ctl.handed_over() && !handed) r.handover_rho = std::hypot(pose.x, pose.y);
      handed = ctl.handed_over();
    }
    r.status = out.status;
    if (out.status != Status::kRunning) break;
    pose = geometry::integrate_arc(pose, out.twist, dt);
  }
  r.pose = pose;
  return r;
}

TEST(PbvsThenIbvs, ReachesTheGoalFromALateralOffsetWherePlainIbvsStalls) {
  const Square sq;
  const auto o = options(sq);
  PbvsThenIbvsController ctl(o);
  const Outcome r = simulate(sq, ctl, {-2.2, 0.3, 0.0});
  EXPECT_EQ(r.status, Status::kConverged);
  EXPECT_LT(std::hypot(r.pose.x, r.pose.y), 0.02);
  EXPECT_LT(std::abs(r.pose.theta), geometry::deg2rad(0.5));
  // The handover is inside the dead zone, the IBVS does the rest.
  ASSERT_TRUE(ctl.handed_over());
  EXPECT_GT(r.handover_rho, 0.0);
  EXPECT_LE(r.handover_rho, o.pbvs.dead_zone_m);
  EXPECT_GT(ctl.handover_time(), 1.0);
  EXPECT_EQ(ctl.retreats(), 0);
  EXPECT_GT(r.steps, 110);  // 2.2 m at most 0.4 m/s
  // Control: the plain law from the same start stalls beside the goal.
  IbvsController plain(o.ibvs);
  const Outcome p = simulate(sq, plain, {-2.2, 0.3, 0.0});
  EXPECT_EQ(p.status, Status::kFailed);
  EXPECT_GT(std::hypot(p.pose.x, p.pose.y), 0.1);
}

TEST(PbvsThenIbvs, BacksAwayWhenStuckBesideTheGoalThenConverges) {
  const Square sq;
  const auto o = options(sq);
  PbvsThenIbvsController ctl(o);
  const Outcome r = simulate(sq, ctl, {-0.15, 0.15, 0.0});
  EXPECT_EQ(r.status, Status::kConverged);
  EXPECT_GE(ctl.retreats(), 1);
  EXPECT_LT(std::hypot(r.pose.x, r.pose.y), 0.02);
  // Control: without the retreat it stays stuck outside the dead zone.
  auto no_retreat = o;
  no_retreat.max_retreats = 0;
  PbvsThenIbvsController stuck(no_retreat);
  const Outcome s = simulate(sq, stuck, {-0.15, 0.15, 0.0}, 1200);
  EXPECT_EQ(s.status, Status::kRunning);
  EXPECT_FALSE(stuck.handed_over());
  EXPECT_GT(std::hypot(s.pose.x, s.pose.y), o.pbvs.dead_zone_m);
}

TEST(PbvsThenIbvs, HandsOverOnlyNearTheGoalsLine) {
  // A wide dead zone (0.2 m) lets the PBVS park beside the goal's line. Handed over there the
  // IBVS stops at a non-goal equilibrium (the control case); with the handover rule the robot
  // backs away, approaches again and ends at the goal.
  const Square sq;
  auto o = options(sq);
  o.pbvs.dead_zone_m = 0.2;
  o.handover_lateral_m = 1.0;  // no lateral condition
  PbvsThenIbvsController loose(o);
  const Outcome l = simulate(sq, loose, {-2.2, 0.5, 0.0});
  ASSERT_TRUE(loose.handed_over());
  EXPECT_GT(std::abs(l.pose.y), 0.02);
  o.handover_lateral_m = 0.02;
  PbvsThenIbvsController strict(o);
  const Outcome r = simulate(sq, strict, {-2.2, 0.5, 0.0}, 4800);
  EXPECT_EQ(r.status, Status::kConverged);
  EXPECT_GE(strict.retreats(), 1);
  EXPECT_LT(std::abs(r.pose.y), o.handover_lateral_m);
  EXPECT_LT(std::hypot(r.pose.x, r.pose.y), 0.02);
}

TEST(PbvsThenIbvs, LostTargetStopsAndBadOptionsThrow) {
  const Square sq;
  auto o = options(sq);
  PbvsThenIbvsController ctl(o);
  estimation::Estimate e;
  const ControlOutput out = ctl.step(vision::Observation{}, e, 0.0);
  EXPECT_EQ(out.status, Status::kLost);
  EXPECT_EQ(out.twist.v, 0.0);
  EXPECT_EQ(out.twist.omega, 0.0);
  o.retreat_m = 0.0;
  EXPECT_THROW(PbvsThenIbvsController{o}, Error);
}

}  // namespace
}  // namespace visnav::control
