// The exploration controller on a synthetic world: a sensor that reveals the true grid in a
// cone ahead of the robot, a kinematic robot, an object seen within a range. It must find the
// object without touching an obstacle, and without an object cover the area before it ends.
#include "visnav/control/exploration.hpp"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "visnav/core/error.hpp"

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

Outcome explore(World& w, ExplorationController& ctl, double max_time) {
  Pose2 robot{0.0, 0.0, 0.0};
  Outcome out;
  const double dt = 0.2;
  for (double t = 0.0; t < max_time; t += dt) {
    w.sense(robot);
    ExplorationStep step;
    step.mapping.ok = true;
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation() = Eigen::Vector3d(robot.x, robot.y, 0.0);
    T.linear() = Eigen::AngleAxisd(robot.theta, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    step.mapping.world_T_camera = T;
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
}

}  // namespace
}  // namespace visnav::control
