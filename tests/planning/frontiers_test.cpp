#include "visnav/planning/frontiers.hpp"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "visnav/core/error.hpp"

namespace visnav::planning {
namespace {

using mapping::Grid;

Grid grid_of(int rows, int cols, std::uint8_t fill) {
  Grid g;
  g.geometry = {0.1, {0.0, 0.0}, cols, rows};
  g.cells = cv::Mat(rows, cols, CV_8U, cv::Scalar(fill));
  return g;
}

const CostmapOptions kCostmap{0.15, 3.0, true};

TEST(Frontiers, BorderBetweenKnownAndUnknownIsOneGroup) {
  Grid g = grid_of(40, 60, mapping::kUnknown);
  g.cells.colRange(0, 30).setTo(mapping::kFree);
  const Costmap m = build_costmap(g, kCostmap);
  const std::vector<Frontier> f = find_frontiers(g, m);
  ASSERT_EQ(f.size(), 1u);
  EXPECT_EQ(f[0].cells.size(), 40u);  // column 29
  EXPECT_NEAR(f[0].length_m, 4.0, 1e-12);
  EXPECT_TRUE(f[0].has_goal);
  EXPECT_NEAR(f[0].goal.x(), 2.95, 1e-9);
  EXPECT_NEAR(f[0].centroid.y(), 2.0, 1e-9);
  GridPlanner planner;
  const FrontierChoice c = choose_frontier(g, m, {0.5, 2.0}, {}, planner);
  EXPECT_EQ(c.status, FrontierStatus::kChosen);
  EXPECT_EQ(c.path.status, PlanStatus::kFound);
  EXPECT_NEAR(c.path.points.back().x(), 2.95, 1e-9);
}

TEST(Frontiers, ExploredMapEndsAndSpecksDoNotKeepItGoing) {
  Grid g = grid_of(30, 30, mapping::kFree);
  const Costmap m = build_costmap(g, kCostmap);
  GridPlanner planner;
  EXPECT_EQ(choose_frontier(g, m, {1.5, 1.5}, {}, planner).status, FrontierStatus::kExplored);
  g.cells.at<std::uint8_t>(10, 10) = mapping::kUnknown;  // a 4-cell frontier ring: below min_cells
  EXPECT_EQ(choose_frontier(g, build_costmap(g, kCostmap), {1.5, 1.5}, {}, planner).status,
            FrontierStatus::kExplored);
  // Control: a larger unknown patch is a frontier.
  g.cells(cv::Rect(20, 20, 4, 4)).setTo(mapping::kUnknown);
  EXPECT_EQ(choose_frontier(g, build_costmap(g, kCostmap), {1.5, 1.5}, {}, planner).status,
            FrontierStatus::kChosen);
}

TEST(Frontiers, UnreachableFrontierIsSkippedNotChosen) {
  // Left: the robot's free room with a frontier at its far end (x = 5.9 m). Right of a wall: a
  // free pocket beside unknown space, larger and nearer by line of sight, but walled off.
  Grid g = grid_of(40, 100, mapping::kUnknown);
  g.cells(cv::Rect(0, 0, 60, 40)).setTo(mapping::kFree);
  g.cells(cv::Rect(20, 0, 3, 40)).setTo(mapping::kOccupied);    // wall at x = 2.0-2.3 m
  g.cells(cv::Rect(23, 0, 37, 40)).setTo(mapping::kFree);       // the pocket, free
  g.cells(cv::Rect(40, 0, 20, 40)).setTo(mapping::kUnknown);    // its frontier at x = 4 m
  g.cells(cv::Rect(0, 0, 20, 40)).setTo(mapping::kFree);        // the robot's side, all known
  g.cells(cv::Rect(0, 30, 20, 10)).setTo(mapping::kUnknown);    // its own (small) frontier
  const Costmap m = build_costmap(g, kCostmap);
  GridPlanner planner;
  FrontierOptions o;
  o.gain_weight = 5.0;  // prefer the big frontier if it were reachable
  const FrontierChoice c = choose_frontier(g, m, {1.0, 1.0}, {}, planner, o);
  ASSERT_EQ(c.status, FrontierStatus::kChosen);
  EXPECT_LT(c.frontier.goal.x(), 2.0);  // the robot's own side
  EXPECT_GE(c.unreachable, 1);
  // Only the walled-off frontier left: "unreachable", which is not "explored".
  g.cells(cv::Rect(0, 30, 20, 10)).setTo(mapping::kFree);
  const FrontierChoice none = choose_frontier(g, build_costmap(g, kCostmap), {1.0, 1.0}, {}, planner, o);
  EXPECT_EQ(none.status, FrontierStatus::kUnreachable);
  EXPECT_GE(none.unreachable, 1);
}

TEST(Frontiers, GoalUnderTheRobotIsSkipped) {
  Grid g = grid_of(40, 60, mapping::kFree);
  g.cells(cv::Rect(8, 8, 4, 4)).setTo(mapping::kUnknown);    // right beside the robot at (1, 1)
  g.cells(cv::Rect(50, 30, 6, 6)).setTo(mapping::kUnknown);  // far
  const Costmap m = build_costmap(g, kCostmap);
  GridPlanner planner;
  FrontierOptions o;
  o.min_goal_distance_m = 0.6;
  o.gain_weight = 0.0;  // nearest wins: the beside-the-robot one, unless it is skipped
  const FrontierChoice c = choose_frontier(g, m, {1.0, 1.0}, {}, planner, o);
  ASSERT_EQ(c.status, FrontierStatus::kChosen);
  EXPECT_GT(c.frontier.goal.x(), 4.0);
  EXPECT_EQ(c.too_close, 1);
  o.min_goal_distance_m = 0.0;  // control: without the rule it picks the one under the robot
  EXPECT_LT(choose_frontier(g, m, {1.0, 1.0}, {}, planner, o).frontier.goal.x(), 1.5);
}

TEST(FrontierExplorer, NoProgressBlacklistsAndMovesOn) {
  Grid g = grid_of(40, 60, mapping::kFree);
  g.cells(cv::Rect(50, 30, 6, 6)).setTo(mapping::kUnknown);  // A: far right
  g.cells(cv::Rect(2, 30, 6, 6)).setTo(mapping::kUnknown);   // B: far left, a bit further
  const Costmap m = build_costmap(g, kCostmap);
  FrontierOptions o;
  o.progress_timeout_s = 5.0;
  o.gain_weight = 0.0;
  FrontierExplorer ex(o, {1.0, 0.0});
  const Eigen::Vector2d robot{3.5, 1.0};
  const FrontierChoice first = ex.update(0.0, g, m, robot);
  ASSERT_EQ(first.status, FrontierStatus::kChosen);
  const Eigen::Vector2d a = first.frontier.goal;
  // The robot does not move: the goal is kept until the timeout, then blacklisted.
  EXPECT_EQ(ex.update(4.0, g, m, robot).frontier.goal, a);
  const FrontierChoice after = ex.update(6.0, g, m, robot);
  ASSERT_EQ(after.status, FrontierStatus::kChosen);
  EXPECT_GT((after.frontier.goal - a).norm(), 2.0);
  ASSERT_EQ(ex.blacklist().size(), 1u);
  // Progress resets the clock: moving 0.5 m nearer every 4 s keeps the goal.
  const Eigen::Vector2d b = after.frontier.goal;
  Eigen::Vector2d p = robot;
  for (double t = 10.0; t < 30.0; t += 4.0) {
    p += 0.5 * (b - p).normalized();
    EXPECT_EQ(ex.update(t, g, m, p).frontier.goal, b);
  }
  // Reached: the goal is dropped; with A blacklisted and B explored, exploration ends.
  g.cells(cv::Rect(2, 30, 6, 6)).setTo(mapping::kFree);
  const FrontierChoice end = ex.update(40.0, g, build_costmap(g, kCostmap), b);
  EXPECT_NE(end.status, FrontierStatus::kChosen);
  EXPECT_THROW(FrontierExplorer(FrontierOptions{0}), Error);
}

}  // namespace
}  // namespace visnav::planning
