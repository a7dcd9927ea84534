#pragma once
// The planned approach before the colour servo, as in the colour-target report (its section
// 3.1.2): a smooth trajectory planned on a map of the known layout along a control line in the
// middle of the corridor, tracked on wheel odometry; the servo takes over once the target is seen
// and the approach's end is reached.
//
// Map: the scenario's world (its boxes and the room's walls) rasterised into an occupancy grid.
// Plan: planning::build_costmap (the hard clearance plus the inflation cost that grows towards
// the walls: the cheapest path is the corridor's middle line, the report's control line) ->
// GridPlanner (A*) -> smooth_path (a B-spline on the A* path's vertices every 0.5 m, so it
// stays on that line) -> TimedPath. Tracking by backstepping on the loop's estimate (odometry)
// and the handover to the servo (IBVS, or whatever the system's controller is):
// control/approach_handover.hpp.
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "systems/runtime_names.hpp"
#include "visnav/control/approach_handover.hpp"
#include "visnav/control/backstepping.hpp"
#include "visnav/mapping/occupancy_grid.hpp"
#include "visnav/planning/grid_planner.hpp"
#include "visnav/planning/path_smoothing.hpp"
#include "visnav/vision/observation.hpp"

namespace visnav::systems {

/// `controller.approach` of an ibvs-colour scenario (its keys: approach_keys()).
struct ApproachConfig {
  Eigen::Vector2d end{0.0, 0.0};     ///< `end: [x, y]`: where the servo takes over
  double resolution_m = 0.05;        ///< map cells
  /// `clearance_m`, `cost_decay`; the map is the known layout: nothing is unknown.
  planning::CostmapOptions costmap = [] {
    planning::CostmapOptions o;
    o.unknown_traversable = false;
    return o;
  }();
  double clearance_weight = 1.0;     ///< A*'s weight of the inflation cost
  /// B-spline control points every this many metres of the A* path (which the inflation cost
  /// keeps on the corridor's middle line); 0: line-of-sight pruning, which cuts across.
  double control_spacing_m = 0.5;
  planning::SpeedProfileOptions speed{0.3, 0.3,
                                      0.3};  ///< `max_v`, `max_accel`, `max_lateral_accel`
  control::BacksteppingGains gains;          ///< `zeta`, `g`
  double robot_radius_m = 0.2;               ///< a true clearance below this is a collision
  /// `handover_tolerance_m`, `detect_frames`, `handover_timeout_s`.
  control::HandoverOptions handover;
};

/// The keys of `controller.approach`.
const ConfigTable<ApproachConfig>& approach_keys();

/// The world's known layout as an occupancy grid: cells whose centre lies within half a cell of
/// a box's footprint, or outside the room's walls, are occupied; the rest free. It covers the
/// room (walls: true) or the boxes with 1 m to spare.
mapping::Grid rasterise_world(const WorldConfig& world, double resolution_m);

/// Exact distance of (x, y) to the nearest box footprint or room wall (0 inside a box).
double world_clearance(const WorldConfig& world, const Eigen::Vector2d& p);

/// The planned approach: the map, the plan, and the wrappers that put it in front of a system's
/// perception and controller.
class CorridorApproach {
 public:
  /// Plans from scenario.start to config.end; visnav::Error (exit 2) if no path exists.
  CorridorApproach(const Scenario& scenario, const ApproachConfig& config);

  /// Puts the approach in front of `parts`' perception and controller.
  void wrap(SystemParts& parts);

  /// metrics.json's "approach" section; false in `ok` when the robot came nearer to a wall than
  /// its radius (a collision) or never handed over.
  nlohmann::json metrics(const RunLog& log, bool& ok) const;
  /// The report's plot: walls, planned (smoothed) and driven paths, the handover.
  std::vector<std::pair<std::string, std::string>> plots(const RunLog& log,
                                                         const geometry::Pose2& goal) const;

  const planning::GridPath& grid_path() const { return grid_path_; }
  const planning::SmoothPath& smooth_path() const { return smooth_; }
  const planning::TimedPath& timed_path() const { return *timed_; }

 private:
  WorldConfig world_;
  ApproachConfig config_;
  geometry::Pose2 start_;
  mapping::Grid map_;
  planning::Costmap costmap_;
  planning::GridPath grid_path_;
  planning::SmoothPath smooth_;
  std::unique_ptr<planning::TimedPath> timed_;
  std::shared_ptr<control::HandoverState> state_ = std::make_shared<control::HandoverState>();
};

}  // namespace visnav::systems
