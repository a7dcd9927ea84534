#pragma once
// Frontier-based exploration (Yamauchi 1997) for "Stereo-Based Visual Navigation of Mobile Robots
// in Unknown Environments" (section 4: the robot explores until it finds the object). A frontier
// cell is a free cell with an unknown 4-neighbour; frontier cells are grouped 8-connected, small
// groups dropped. Each group's goal is its allowed cell nearest to the group's centroid. The next
// goal minimises  path_length - gain_weight * frontier_length  (distance against expected gain),
// over the goals that A* reaches, that are not blacklisted and not under the robot.
//
// What users of the ROS frontier explorers report, and what this does about it:
//  - stuck on an unreachable frontier: goals A* cannot reach are skipped when choosing, and a goal
//    without progress for progress_timeout_s is blacklisted (FrontierExplorer);
//  - goals at the robot's own position: frontiers nearer than min_goal_distance_m are skipped;
//  - exploration ending early: it ends only when no frontier group of min_cells remains
//    (status kExplored), which is told apart from "frontiers left but none reachable"
//    (kUnreachable).
#include <Eigen/Core>
#include <string_view>
#include <vector>

#include "visnav/planning/grid_planner.hpp"

namespace visnav::planning {

struct FrontierOptions {
  int min_cells = 5;                  ///< smaller groups are noise
  double min_goal_distance_m = 0.5;   ///< nearer goals are "under the robot"
  double gain_weight = 1.0;           ///< metres of path worth one metre of frontier
  double blacklist_radius_m = 0.5;    ///< goals this near a blacklisted one are skipped
  double goal_tolerance_m = 0.3;      ///< FrontierExplorer: reached
  double progress_m = 0.2;            ///< FrontierExplorer: this much nearer counts as progress
  double progress_timeout_s = 15.0;   ///< ... within this time, else the goal is blacklisted
  void validate() const;
};

struct Frontier {
  std::vector<Eigen::Vector2i> cells;  ///< (row, col)
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
  Eigen::Vector2d goal = Eigen::Vector2d::Zero();  ///< nearest allowed frontier cell's centre
  bool has_goal = false;                           ///< false: no cell of it is allowed
  double length_m = 0.0;                           ///< cells x resolution
};

/// The frontier groups of `grid` with at least min_cells cells, largest first; goals from
/// `costmap` (the same geometry).
std::vector<Frontier> find_frontiers(const mapping::Grid& grid, const Costmap& costmap,
                                     const FrontierOptions& options = {});

enum class FrontierStatus { kChosen, kExplored, kUnreachable };
std::string_view to_string(FrontierStatus s);

struct FrontierChoice {
  FrontierStatus status = FrontierStatus::kExplored;
  Frontier frontier;
  GridPath path;
  double score = 0.0;
  int frontiers = 0;  ///< groups found
  int unreachable = 0, blacklisted = 0, too_close = 0;  ///< why the others were skipped
};

FrontierChoice choose_frontier(const mapping::Grid& grid, const Costmap& costmap,
                               const Eigen::Vector2d& robot,
                               const std::vector<Eigen::Vector2d>& blacklist, GridPlanner& planner,
                               const FrontierOptions& options = {});

/// The exploration state across map updates: the current goal, progress towards it, and the
/// blacklist. Call update() whenever the map has grown or the robot has moved.
class FrontierExplorer {
 public:
  explicit FrontierExplorer(FrontierOptions options = {}, AStarOptions planner = {});
  /// A new choice when there is no goal, the goal was reached, it stopped being a frontier, no
  /// progress was made within the timeout (the goal is blacklisted), or `replan` is set; else
  /// the current goal with a path replanned on the new map.
  FrontierChoice update(double t, const mapping::Grid& grid, const Costmap& costmap,
                        const Eigen::Vector2d& robot, bool replan = false);
  const std::vector<Eigen::Vector2d>& blacklist() const { return blacklist_; }
  bool has_goal() const { return has_goal_; }
  const Eigen::Vector2d& goal() const { return goal_; }

 private:
  FrontierOptions options_;
  GridPlanner planner_;
  std::vector<Eigen::Vector2d> blacklist_;
  bool has_goal_ = false;
  Eigen::Vector2d goal_ = Eigen::Vector2d::Zero();
  double best_distance_ = 0.0, progress_time_ = 0.0;
};

}  // namespace visnav::planning
