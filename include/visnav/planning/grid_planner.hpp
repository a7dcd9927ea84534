#pragma once
// Shortest safe paths on an occupancy grid, for "Stereo-Based Visual Navigation of Mobile Robots
// in Unknown Environments" (section 4: A* on the global map, keeping away from obstacles).
//
// The costmap follows what ROS users know from Nav2's inflation layer: the distance d of every
// cell centre to the nearest occupied cell centre (cv::distanceTransform, exact L2); cells with
// d < clearance_m are forbidden (the robot's radius plus a margin: the hard clearance), and past
// it a soft cost 252 exp(-k (d - clearance_m)) in [0, 252] discourages passing close. A* is
// 8-connected with the octile heuristic; a step from cell a to neighbour b costs
// its length x (1 + clearance_weight x cost(b) / 252 + unknown_cost x [b unknown]), so with
// clearance_weight = 0 and unknown_cost = 0 the result is a shortest 8-connected path among the
// allowed cells. Diagonal steps may not cut the corner of a forbidden cell.
//
// The search's open list is a bucket queue on f (bucket width a small fraction of a cell, last in
// first out within a bucket, which prefers the deeper node among near-ties); a node whose g
// improves after it was expanded is expanded again, and the search stops only when no bucket
// below the goal's g is left, so the cost is the optimum (not within a bucket width of it).
#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <string_view>
#include <vector>

#include "visnav/mapping/occupancy_grid.hpp"

namespace visnav::planning {

struct CostmapOptions {
  double clearance_m = 0.3;       ///< hard: nearer to an obstacle than this is forbidden
  double cost_decay_per_m = 3.0;  ///< k of the inflation cost 252 exp(-k (d - clearance))
  /// Unknown cells: traversable (true, as Nav2's allow_unknown, which exploration needs: its goals
  /// lie on the border of the unknown) or forbidden. They never count as obstacles for d.
  bool unknown_traversable = true;
  /// distance_m is stored as min(d, max_distance_m) (>= clearance_m and > 0: occupied cells
  /// alone are at 0). Infinity: exact everywhere. Any value >= influence_radius_m(*this) leaves
  /// the cost layer unchanged; a finite one is what lets update_costmap touch only a window (a
  /// change can then reach max_distance_m, no farther).
  double max_distance_m = std::numeric_limits<double>::infinity();
  void validate() const;
};

/// The distance past which the inflation cost rounds to 0 (cost_decay_per_m = 0: the cost is 252
/// on every allowed cell, so the clearance itself). validate()s the options.
double influence_radius_m(const CostmapOptions& options);

struct Costmap {
  mapping::GridGeometry geometry;
  cv::Mat distance_m;  ///< CV_32F: distance of each cell centre to the nearest occupied centre
                       ///< (m, at most options.max_distance_m)
  cv::Mat cost;        ///< CV_8U: 0..252 inflation cost, 255 forbidden
  cv::Mat unknown;     ///< CV_8U: 1 where the map cell is unknown
  CostmapOptions options;  ///< what it was built with (update_costmap reuses them)
  bool allowed(int r, int c) const { return cost.at<std::uint8_t>(r, c) != kForbidden; }
  static constexpr std::uint8_t kForbidden = 255;
};

Costmap build_costmap(const mapping::Grid& grid, const CostmapOptions& options = {});
/// The same into `out`, reusing its buffers when the size matches (a replanning loop's costmap;
/// cv::Mat copies of `out` share those buffers and see them overwritten).
void build_costmap(const mapping::Grid& grid, const CostmapOptions& options, Costmap& out);

struct CostmapUpdate {
  cv::Rect written;     ///< cells whose layers were rewritten: the changed box grown by the margin
  cv::Rect recomputed;  ///< the distance transform's window: the box grown by twice the margin
};

/// Brings `map` up to date with `grid`, which differs from the grid `map` was built from only
/// inside `changed` (cells; e.g. LogOddsGrid::fuse's window). Afterwards `map` equals
/// build_costmap(grid, map.options) cell for cell. `changed` is first narrowed to the bounding
/// box of the cells whose state (occupied, unknown, free) differs from what `map` holds; the
/// margin is map.options.max_distance_m in cells (rounded up), which must be finite: outside the
/// box grown by it no capped distance can change, and every distance inside it is decided by the
/// obstacles within one more margin. Nothing differs: nothing written (empty rectangles).
CostmapUpdate update_costmap(Costmap& map, const mapping::Grid& grid, const cv::Rect& changed);

struct AStarOptions {
  double clearance_weight = 1.0;  ///< weight of the inflation cost (0: shortest path)
  double unknown_cost = 0.0;      ///< extra cost per metre through unknown cells
  void validate() const;
};

enum class PlanStatus { kFound, kNoPath, kStartBlocked, kGoalBlocked };
std::string_view to_string(PlanStatus s);

struct GridPath {
  PlanStatus status = PlanStatus::kNoPath;
  std::vector<Eigen::Vector2i> cells;   ///< (row, col) from start to goal
  std::vector<Eigen::Vector2d> points;  ///< cell centres (m), same order
  double length_m = 0.0;                ///< centre to centre
  double cost = 0.0;                    ///< the A* cost of the path (m-equivalent)
  int expanded = 0;                     ///< cells taken off the open list
  /// The smallest distance to an obstacle along the path (infinity on an empty map).
  double min_clearance_m = 0.0;
};

/// A* search. Reuses its buffers across calls (one planner per thread), hence a class.
class GridPlanner {
 public:
  explicit GridPlanner(AStarOptions options = {});
  /// start and goal in metres. Outside the grid or on a forbidden cell: kStartBlocked /
  /// kGoalBlocked; no connection: kNoPath after the reachable cells are exhausted (never a hang).
  GridPath plan(const Costmap& map, const Eigen::Vector2d& start, const Eigen::Vector2d& goal);
  const AStarOptions& options() const { return options_; }

 private:
  AStarOptions options_;
  // One record per cell, so that a visit touches one cache line (the grids are megabytes).
  struct Node {
    double g;
    std::int32_t parent;
    std::uint32_t state;  ///< 2 search_: seen this search; 2 search_ + 1: expanded
  };
  std::vector<Node> nodes_;
  /// The bucket queue's ring of buckets (cell indices), kept with their capacity across calls.
  std::vector<std::vector<std::int32_t>> buckets_;

  /// A* from cell (sr, sc) to (gr, gc); true if the goal was reached (the path in nodes_).
  bool search(const Costmap& map, int sr, int sc, int gr, int gc, int& expanded);
  /// The path found by search() back from the goal: cells, points, clearance, length, cost.
  void trace_path(const Costmap& map, std::int32_t goal_index, GridPath& out) const;
  std::uint32_t search_ = 0;
};

}  // namespace visnav::planning
