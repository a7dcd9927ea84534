#pragma once
// A safe shortest path on a ROS map_server map, end to end: the map read, its costmap, A* with
// clearance and the B-spline smoothing (grid_planner.hpp, path_smoothing.hpp). The one code path
// behind `visnav plan` and the Python binding visnav.plan().
#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>

#include "visnav/mapping/occupancy_grid.hpp"
#include "visnav/planning/grid_planner.hpp"
#include "visnav/planning/path_smoothing.hpp"

namespace visnav::planning {

/// The options of `visnav plan`, one per flag.
struct MapPlanOptions {
  double clearance = 0.3;         ///< m: hard clearance (CostmapOptions::clearance_m)
  double clearance_weight = 1.0;  ///< weight of the soft inflation cost (0: shortest path)
  double cost_decay = 3.0;        ///< 1/m: k of the inflation cost 252 exp(-k (d - clearance))
  std::string unknown = "allow";  ///< unknown cells: allow | forbid
  double unknown_cost = 0.0;      ///< extra cost per metre through unknown cells
};

struct MapPlan {
  std::string map;  ///< the map YAML, as given
  Eigen::Vector2d start{0, 0}, goal{0, 0};
  MapPlanOptions options;
  mapping::Grid grid;
  Costmap costmap;
  GridPath path;
  SmoothPath smoothed;  ///< empty unless found()
  bool found() const { return path.status == PlanStatus::kFound; }
};

/// Plans from `start` to `goal` (metres, map frame) on the map_server map `map_yaml`. A path not
/// found is a status (no-path, start-blocked, goal-blocked), not an error; visnav::Error for a bad
/// map (mapping::read_ros_map), bad options or non-finite points.
MapPlan plan_on_map(const std::string& map_yaml, const Eigen::Vector2d& start,
                    const Eigen::Vector2d& goal, const MapPlanOptions& options = {});

/// What `visnav plan --json` prints and writes to plan.json: status, map, start, goal,
/// clearance_m, clearance_weight, expanded and, when found, length_m, cost, min_clearance_m,
/// path ([x, y] cell centres) and smoothed {length_m, spline, min_clearance_m, samples
/// ([x, y, heading])}.
nlohmann::json map_plan_json(const MapPlan& plan);

}  // namespace visnav::planning
