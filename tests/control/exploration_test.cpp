// The exploration controller on a synthetic world: a sensor that reveals the true grid in a
// cone ahead of the robot, a kinematic robot, an object seen within a range. It must find the
// object without touching an obstacle, and without an object cover the area before it ends.
#include "visnav/control/exploration.hpp"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "visnav/core/error.hpp"
#include "visnav/geometry/se3.hpp"

namespace visnav::control {
namespace {

using geometry::Pose2;

struct World {
  mapping::Grid truth, known;
  std::optional<Eigen::Vector3d> object;

  World() {
    truth.geometry = {0.1, {-6.0, -8.0}, 160, 160};  // x in [-6, 10], y in [-8, 8]
    truth.cells = cv::Mat(160, 160, CV_8U, cv::Scalar(mapping::kFree));
    auto box = [&](double x0, double y0, double x1, double y1) {
      cv::rectangle(truth.cells, cv::Point((x0 + 6) * 10, (y0 + 8) * 10),
                    cv::Point((x1 + 6) * 10, (y1 + 8) * 10), cv::Scalar(mapping::kOccupied),
                    cv::FILLED);
    };
    box(2.0, -1.0, 3.0, 1.5);  // right ahead of the start
    box(-3.0, 2.0, 1.0, 2.6);  // a wall on the left
    box(5.0, -5.0, 6.0, -2.0);
    box(-4.0, -5.0, -3.0, -3.5);
    known.geometry = truth.geometry;
    known.cells = cv::Mat(truth.cells.size(), CV_8U, cv::Scalar(mapping::kUnknown));
  }
  // Reveals what a camera at `p` sees: 5 m, +-38 deg, no occlusion (enough for the logic).
  void sense(const Pose2& p) {
    for (int r = 0; r < truth.cells.rows; ++r)
      for (int c = 0; c < truth.cells.cols; ++c) {
        const Eigen::Vector2d d = truth.geometry.cell_centre(r, c) - Eigen::Vector2d(p.x, p.y);
        if (d.norm() > 5.0 || d.norm() < 0.3) continue;
        if (std::abs(geometry::wrap_angle(std::atan2(d.y(), d.x()) - p.theta)) > 0.66) continue;
        known.cells.at<std::uint8_t>(r, c) = truth.cells.at<std::uint8_t>(r, c);
      }
  }
  double clearance(const Pose2& p) const {
    double best = 1e9;
    for (int r = 0; r < truth.cells.rows; ++r)
      for (int c = 0; c < truth.cells.cols; ++c)
        if (truth.cells.at<std::uint8_t>(r, c) == mapping::kOccupied)
          best =
              std::min(best, (truth.geometry.cell_centre(r, c) - Eigen::Vector2d(p.x, p.y)).norm());
    return best;
  }
};

struct Outcome {
  Status status = Status::kRunning;
  ExplorationPhase phase = ExplorationPhase::kStarting;
  double min_clearance = 1e9, time = 0.0;
  double known_fraction = 0.0;
};

// A mapped step with the camera at the robot's pose (identity camera mount: the map frame).
ExplorationStep mapped_at(const Pose2& robot) {
  ExplorationStep step;
  step.mapping.ok = true;
  step.mapping.world_T_camera = geometry::to_isometry(robot);
  return step;
}

Outcome explore(World& w, ExplorationController& ctl, double max_time) {
  Pose2 robot{0.0, 0.0, 0.0};
  Outcome out;
  const double dt = 0.2;
  for (double t = 0.0; t < max_time; t += dt) {
    w.sense(robot);
    ExplorationStep step = mapped_at(robot);
    const Eigen::Isometry3d& T = step.mapping.world_T_camera;
    if (w.object) {
      const Eigen::Vector3d d = *w.object - T.translation();
      if (d.head<2>().norm() < 4.0 &&
          std::abs(geometry::wrap_angle(std::atan2(d.y(), d.x()) - robot.theta)) < 0.5) {
        step.object.found = true;
        step.object.position_camera = T.inverse() * *w.object;
      }
    }
    vision::Observation o;
    o.valid = true;
    o.payload = step;
    const ControlOutput u = ctl.step(o, {}, t);
    out.status = u.status;
    out.phase = ctl.phase();
    out.time = t;
    if (u.status != Status::kRunning) break;
    geometry::Twist2 tw = u.twist;
    tw.v = std::clamp(tw.v, -0.35, 0.35);
    tw.omega = std::clamp(tw.omega, -0.6, 0.6);
    robot = geometry::integrate_arc(robot, tw, dt);
    out.min_clearance = std::min(out.min_clearance, w.clearance(robot));
  }
  int free = 0, seen = 0;
  for (int r = 0; r < w.truth.cells.rows; ++r)
    for (int c = 0; c < w.truth.cells.cols; ++c) {
      if (w.truth.cells.at<std::uint8_t>(r, c) != mapping::kFree) continue;
      ++free;
      seen += w.known.cells.at<std::uint8_t>(r, c) != mapping::kUnknown;
    }
  out.known_fraction = static_cast<double>(seen) / free;
  return out;
}

// The miniature scenes below: a 16 m x 16 m grid of 0.1 m cells from (-6, -8), all in `state`,
// and rectangles [x0, x1] x [y0, y1] (metres) set on it.
mapping::Grid miniature_grid(std::uint8_t state) {
  mapping::Grid g;
  g.geometry = {0.1, {-6.0, -8.0}, 160, 160};
  g.cells = cv::Mat(160, 160, CV_8U, cv::Scalar(state));
  return g;
}

void fill_rect(mapping::Grid& g, double x0, double y0, double x1, double y1, std::uint8_t state) {
  auto row = [](double y) { return static_cast<int>(std::lround((y + 8.0) * 10.0)); };
  auto col = [](double x) { return static_cast<int>(std::lround((x + 6.0) * 10.0)); };
  g.cells(cv::Range(row(y0), row(y1)), cv::Range(col(x0), col(x1))).setTo(state);
}

ExplorationOptions options() {
  ExplorationOptions o;
  o.area_min = {-6.0, -8.0};
  o.area_max = {10.0, 8.0};
  o.costmap.clearance_m = 0.45;
  return o;
}

TEST(Exploration, FindsAnObjectBehindTheRobotWithoutTouchingAnything) {
  World w;
  w.object = Eigen::Vector3d(-4.5, 5.0, 0.25);  // behind, to the left, beyond the wall
  ExplorationController ctl([&] { return w.known; }, Eigen::Isometry3d::Identity(), options());
  const Outcome r = explore(w, ctl, 400.0);
  EXPECT_EQ(r.status, Status::kConverged);
  EXPECT_EQ(r.phase, ExplorationPhase::kFound);
  ASSERT_TRUE(ctl.object_in_map().has_value());
  EXPECT_LT((*ctl.object_in_map() - *w.object).norm(), 1e-9);
  EXPECT_GT(r.min_clearance, 0.3);  // the hard clearance is 0.45 m (cells: 0.05 m slack)
  EXPECT_GE(ctl.goals().size(), 2u);
  std::printf("found after %.1f s, %zu goals, min clearance %.2f m\n", r.time, ctl.goals().size(),
              r.min_clearance);
}

TEST(Exploration, WithoutAnObjectItCoversTheAreaBeforeEnding) {
  World w;
  ExplorationController ctl([&] { return w.known; }, Eigen::Isometry3d::Identity(), options());
  const Outcome r = explore(w, ctl, 1500.0);
  EXPECT_EQ(r.status, Status::kFailed);
  EXPECT_EQ(r.phase, ExplorationPhase::kExplored);  // not "stuck", not early
  EXPECT_GT(r.known_fraction, 0.9);
  EXPECT_GT(r.min_clearance, 0.3);
  std::printf("explored after %.1f s: %.1f %% of the free cells seen, %zu goals, %zu blacklisted\n",
              r.time, 100.0 * r.known_fraction, ctl.goals().size(), ctl.blacklist().size());
}

// Seed 14 of stereo-explore in miniature: stereo saw only a box's near face, so its interior and
// far side are unknown, and unknown cells are traversable. The first plan, to the frontier beyond
// the box, must keep its clearance from the true box; planned as free, it cuts through it.
double first_plan_clearance_to_box(double unseen_depth_m) {
  mapping::Grid known = miniature_grid(mapping::kUnknown);
  fill_rect(known, -1.1, -1.6, 5.0, 1.6, mapping::kOccupied);  // a walled corridor, open at x = 5
  fill_rect(known, -1.0, -1.5, 5.0, 1.5, mapping::kFree);      // seen ground; the frontier at x = 5
  fill_rect(known, 2.1, -0.3, 2.7, 0.3, mapping::kUnknown);    // the box's unseen interior and back
  fill_rect(known, 2.0, -0.3, 2.1, 0.3, mapping::kOccupied);   // its near face, the only part seen
  ExplorationOptions o = options();
  o.unseen_obstacle_depth_m = unseen_depth_m;
  ExplorationController ctl([&] { return known; }, Eigen::Isometry3d::Identity(), o);
  ExplorationStep step;
  step.mapping.ok = true;
  vision::Observation obs;
  obs.valid = true;
  obs.payload = step;
  ctl.step(obs, {}, 0.0);
  EXPECT_FALSE(ctl.plans().empty());
  double clearance = 1e9;  // to the true box, x in [2.0, 2.7], y in [-0.3, 0.3]
  for (const auto& [t, samples] : ctl.plans())
    for (const Pose2& p : samples) {
      const double dx = std::max({2.0 - p.x, 0.0, p.x - 2.7});
      const double dy = std::max({-0.3 - p.y, 0.0, p.y - 0.3});
      clearance = std::min(clearance, std::hypot(dx, dy));
    }
  return clearance;
}

TEST(Exploration, KeepsClearOfTheUnseenSideOfAnObstacle) {
  const double with_depth = first_plan_clearance_to_box(0.5);
  const double as_free = first_plan_clearance_to_box(0.0);  // the control: the old planning
  std::printf("first plan's clearance to the box: %.2f m (unknown planned as free: %.2f m)\n",
              with_depth, as_free);
  EXPECT_GT(with_depth, 0.35);  // hard clearance 0.45 m from cell centres (half a cell slack)
  EXPECT_LT(as_free, 0.25);     // the robot's radius: the old plan touches the box
}

// Seeds 10 and 12 of stereo-explore in miniature: the ball is seen 8 m away, and its standoff
// point (3 m before it) falls on an obstacle, where A* may not end. The robot must still drive
// nearer along the line of sight; before, the approach was dropped and it explored elsewhere.
TEST(Exploration, ApproachesAFarSightingWhoseStandoffIsBlocked) {
  mapping::Grid known = miniature_grid(mapping::kUnknown);
  fill_rect(known, -1.0, -3.0, 9.0, 3.0, mapping::kFree);
  fill_rect(known, 4.6, -0.6, 5.4, 0.6, mapping::kOccupied);  // over the standoff point (5, 0)
  ExplorationController ctl([&] { return known; }, Eigen::Isometry3d::Identity(), options());
  ExplorationStep step;
  step.mapping.ok = true;
  step.object.found = true;
  step.object.position_camera = {8.0, 0.0, 0.25};  // identity camera: the map frame
  vision::Observation obs;
  obs.valid = true;
  obs.payload = step;
  ctl.step(obs, {}, 0.0);
  EXPECT_EQ(ctl.phase(), ExplorationPhase::kApproaching);
  ASSERT_FALSE(ctl.plans().empty());
  const Pose2 end = ctl.plans().back().second.back();
  std::printf("approach ends at (%.2f, %.2f)\n", end.x, end.y);
  EXPECT_NEAR(end.y, 0.0, 0.15);  // on the line of sight
  EXPECT_GT(end.x, 3.5);          // as near as the box's clearance lets it (4.6 - 0.45 m)
  EXPECT_LT(end.x, 4.3);
}

// The approach 1 m or less before its standoff point at a periodic replan: it goes on (before,
// plan_approach skipped every point nearer than min_approach_m, the goal too, and dropped it).
TEST(Exploration, AnApproachNearlyThereGoesOnAtAReplan) {
  mapping::Grid known = miniature_grid(mapping::kFree);
  ExplorationController ctl([&] { return known; }, Eigen::Isometry3d::Identity(), options());
  auto step_at = [&](double x, double t, bool seen) {
    ExplorationStep step;
    step.mapping.ok = true;
    step.mapping.world_T_camera = Eigen::Isometry3d::Identity();
    step.mapping.world_T_camera.translation() = Eigen::Vector3d(x, 0.0, 0.0);
    if (seen) {  // 8 m ahead: the standoff point is (5, 0)
      step.object.found = true;
      step.object.position_camera = {8.0 - x, 0.0, 0.25};
    }
    vision::Observation obs;
    obs.valid = true;
    obs.payload = step;
    ctl.step(obs, {}, t);
  };
  step_at(0.0, 0.0, true);
  ASSERT_EQ(ctl.phase(), ExplorationPhase::kApproaching);
  step_at(4.3, 3.2, false);  // 0.7 m before the standoff point, the 3 s replan
  EXPECT_EQ(ctl.phase(), ExplorationPhase::kApproaching);
  ASSERT_FALSE(ctl.plans().empty());
  EXPECT_NEAR(ctl.plans().back().second.back().x, 5.0, 0.15);
}

// Seeds 14, 19 and 21 of stereo-explore in miniature: the ball, 5 m ahead, is seen in the left
// image only (an obstacle's edge right of the line of sight hides it from the right camera). The
// robot must leave the line of sight for a viewpoint on its left, turn to face the ball there,
// and, still unconfirmed, try the other side; before, it drove along the same line.
TEST(Exploration, ViewsABallSeenByOneCameraFromOffTheLineOfSight) {
  mapping::Grid known = miniature_grid(mapping::kUnknown);
  fill_rect(known, -1.0, -4.0, 9.0, 4.0, mapping::kFree);
  fill_rect(known, 4.0, -0.6, 4.3, -0.1, mapping::kOccupied);  // the occluder, right of the line of sight
  const Eigen::Vector2d ball(5.0, 0.0);
  for (const int frames : {3, 0}) {  // 0: no viewpoints (the control)
    ExplorationOptions o = options();
    o.viewpoint_frames = frames;
    ExplorationController ctl([&] { return known; }, Eigen::Isometry3d::Identity(), o);
    Pose2 robot{0.0, 0.0, 0.0};
    bool turned_at_first = false;  // on the spot, at the first viewpoint
    Pose2 when_second{1e9, 1e9, 0.0};  // where it was when it chose the second viewpoint
    for (double t = 0.0; t < 60.0; t += 0.2) {
      ExplorationStep step = mapped_at(robot);
      const Eigen::Isometry3d& T = step.mapping.world_T_camera;
      if (t < 0.5) {  // three frames: in the left image, not in the right one
        step.object.left.found = true;
        step.object.left.area_px = 400;
        step.object.reason = "not in right";
        step.object.left_position_camera = T.inverse() * Eigen::Vector3d(ball.x(), ball.y(), 0.25);
      }
      vision::Observation obs;
      obs.valid = true;
      obs.payload = step;
      const ControlOutput u = ctl.step(obs, {}, t);
      const std::vector<Eigen::Vector2d>& goals = ctl.viewpoint_goals();
      if (goals.size() == 1 && ctl.phase() == ExplorationPhase::kViewpoint && u.twist.v == 0.0 &&
          u.twist.omega != 0.0 && (Eigen::Vector2d(robot.x, robot.y) - goals[0]).norm() < 0.4) {
        turned_at_first = true;
      }
      if (goals.size() >= 2) {
        when_second = robot;
        break;
      }
      geometry::Twist2 tw = u.twist;
      tw.v = std::clamp(tw.v, -0.35, 0.35);
      tw.omega = std::clamp(tw.omega, -0.6, 0.6);
      robot = geometry::integrate_arc(robot, tw, 0.2);
    }
    if (frames == 0) {
      EXPECT_TRUE(ctl.viewpoint_goals().empty());
      continue;
    }
    ASSERT_EQ(ctl.viewpoint_goals().size(), 2u);
    const Eigen::Vector2d first = ctl.viewpoint_goals()[0], second = ctl.viewpoint_goals()[1];
    const Eigen::Vector2d d = ball - Eigen::Vector2d(when_second.x, when_second.y);
    const double facing_error =
        std::abs(geometry::wrap_angle(std::atan2(d.y(), d.x()) - when_second.theta));
    std::printf("viewpoints (%.2f, %.2f) then (%.2f, %.2f); at the first, facing the ball within "
                "%.3f rad\n",
                first.x(), first.y(), second.x(), second.y(), facing_error);
    EXPECT_NEAR((first - ball).norm(), 3.0, 0.6);
    EXPECT_GT(first.y(), 1.0);    // the robot's left: off the line, away from the occluder
    EXPECT_LT(second.y(), -1.0);  // then the other side
    EXPECT_TRUE(turned_at_first);  // it turned on the spot there to face the ball,
    EXPECT_LT((Eigen::Vector2d(when_second.x, when_second.y) - first).norm(), 0.4);
    EXPECT_LT(facing_error, 0.1);  // and faced it while it waited
  }
}

TEST(Exploration, WaitsForTheMapAndValidatesOptions) {
  World w;
  ExplorationController ctl([&] { return w.known; }, Eigen::Isometry3d::Identity(), options());
  vision::Observation o;  // invalid: no map frame yet
  const ControlOutput u = ctl.step(o, {}, 0.0);
  EXPECT_EQ(u.status, Status::kRunning);
  EXPECT_EQ(u.twist.v, 0.0);
  EXPECT_EQ(u.twist.omega, 0.0);
  ExplorationOptions bad = options();
  bad.area_max = bad.area_min;
  EXPECT_THROW(ExplorationController([&] { return w.known; }, Eigen::Isometry3d::Identity(), bad),
               Error);
  bad = options();
  bad.unseen_obstacle_depth_m = -0.1;
  EXPECT_THROW(ExplorationController([&] { return w.known; }, Eigen::Isometry3d::Identity(), bad),
               Error);
}

}  // namespace
}  // namespace visnav::control
