#include "visnav/planning/map_plan.hpp"

#include "visnav/core/error.hpp"
#include "visnav/mapping/map_file.hpp"

namespace visnav::planning {

MapPlan plan_on_map(const std::string& map_yaml, const Eigen::Vector2d& start,
                    const Eigen::Vector2d& goal, const MapPlanOptions& options) {
  require(options.unknown == "allow" || options.unknown == "forbid",
          "--unknown must be allow or forbid, got '{}'", options.unknown);
  MapPlan p;
  p.map = map_yaml;
  p.start = start;
  p.goal = goal;
  p.options = options;
  p.grid = mapping::read_ros_map(map_yaml);
  CostmapOptions co;
  co.clearance_m = options.clearance;
  co.cost_decay_per_m = options.cost_decay;
  co.unknown_traversable = options.unknown == "allow";
  p.costmap = build_costmap(p.grid, co);
  GridPlanner planner({options.clearance_weight, options.unknown_cost});
  p.path = planner.plan(p.costmap, start, goal);
  if (p.found()) p.smoothed = smooth_path(p.costmap, p.path);
  return p;
}

nlohmann::json map_plan_json(const MapPlan& p) {
  nlohmann::json j = {{"status", to_string(p.path.status)},
                      {"map", p.map},
                      {"start", {p.start.x(), p.start.y()}},
                      {"goal", {p.goal.x(), p.goal.y()}},
                      {"clearance_m", p.options.clearance},
                      {"clearance_weight", p.options.clearance_weight},
                      {"expanded", p.path.expanded}};
  if (!p.found()) return j;
  nlohmann::json pts = nlohmann::json::array(), samples = nlohmann::json::array();
  for (const Eigen::Vector2d& x : p.path.points) pts.push_back({x.x(), x.y()});
  for (const geometry::Pose2& x : p.smoothed.samples) samples.push_back({x.x, x.y, x.theta});
  j["length_m"] = p.path.length_m;
  j["cost"] = p.path.cost;
  j["min_clearance_m"] = p.path.min_clearance_m;
  j["path"] = pts;
  j["smoothed"] = {{"length_m", p.smoothed.length_m},
                   {"spline", p.smoothed.spline},
                   {"min_clearance_m", p.smoothed.min_clearance_m},
                   {"samples", samples}};
  return j;
}

}  // namespace visnav::planning
