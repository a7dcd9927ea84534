#pragma once
// The hybrid visual map of "Unicycle-like Robots with Eye-In-Hand Monocular Cameras: from PBVS
// Towards IBVS" (section 1.3.4) as system `visual-map`: an exploration run drives a route through
// a textured room and builds the map (or a saved map is loaded), then the robot, kidnapped to
// `robot.start`, recognises its node by SIFT retrieval, plans the node path to the goal node and
// servos node to node with the PBVS law, localised by PnP on each node's triangulated features
// and wheel odometry between fixes. Simulation only (the exploration is simulated). Sections
// read by its key tables; docs/scenario-keys.md lists the keys.
#include <memory>
#include <nlohmann/json.hpp>

#include "systems/runtime_names.hpp"
#include "visnav/control/node_servo.hpp"
#include "visnav/control/waypoint_follower.hpp"
#include "visnav/estimation/odometry_fixes.hpp"
#include "visnav/mapping/map_navigation.hpp"
#include "visnav/sim/simulated_camera.hpp"

namespace visnav::systems {

struct VisualMapConfig {
  std::string map_file;  ///< load this map instead of exploring (empty: explore)
  mapping::MapBuildOptions build;
  mapping::MapNavigationOptions navigation;
  geometry::Pose2 explore_start{0.0, 0.0, 0.0};
  std::vector<Eigen::Vector2d> route;  ///< the exploration's waypoints (world frame)
  double explore_dt = 0.2;             ///< exploration frame period, s
  double explore_max_time = 300.0;
  /// A sweep explores once (with the scenario's seed) and every start drives in that map, as a
  /// user builds the map once; false: each start explores its own map with its own seed.
  bool explore_once_per_sweep = true;
  control::WaypointFollower::Options follower;
  control::PbvsFovController::Options law;
  /// Blend of a new PnP fix into the odometry-propagated pose (1 = take the fix as is).
  double fix_gain = 0.5;
};

VisualMapConfig parse_visual_map_config(const Scenario& scenario);
SystemInfo visual_map_system();

class VisualMapPipeline : public SimulatedPipeline {
 public:
  explicit VisualMapPipeline(const Scenario& scenario);
  VisualMapPipeline(const VisualMapPipeline&) = delete;
  VisualMapPipeline& operator=(const VisualMapPipeline&) = delete;

  Loop loop() override;
  const std::vector<Eigen::Vector2d>& desired_pixels() const override { return desired_; }
  /// The goal node's true pose (world frame).
  geometry::Pose2 goal_pose() const override { return goal_world_; }
  nlohmann::json metrics(const RunResult& run, const RunLog& log) const override;
  /// The map graph (nodes, edges, the exploration's and the navigation's paths).
  std::vector<std::pair<std::string, std::string>> extra_plots(const RunLog& log) const override;
  /// map.yml and the key images.
  void write_files(const std::string& folder) const override;

  const mapping::VisualMap& map() const { return perception_->map(); }

 private:
  /// Drives the exploration route on a robot of its own and builds the map (steps 1-6).
  mapping::VisualMap explore(sim::Renderer& renderer, Rng rng);
  estimation::Estimate estimate(const vision::Observation& observation,
                                const geometry::Pose2& odometry);
  /// A map pose in the world (simulation: where the exploration started).
  geometry::Pose2 to_world(const geometry::Pose2& map_pose) const;

  /// metrics.json's map.landmarks: the triangulation and the landmark EKF against the truth.
  nlohmann::json landmark_errors(const mapping::VisualMap& map) const;

  VisualMapConfig config_;
  geometry::Pose2 world_T_map_;
  /// The landmark EKF's points of the exploration (VisualMapBuilder::ekf_points), per node.
  std::vector<std::vector<std::optional<Eigen::Vector3d>>> ekf_points_;
  bool world_known_ = false;  ///< world_T_map_ known (explored here, or true poses in the file)
  std::vector<geometry::Pose2> explore_path_;  ///< true poses of the exploration (world)
  double explore_time_ = 0.0;
  geometry::Pose2 goal_world_;
  std::vector<Eigen::Vector2d> desired_;
  std::unique_ptr<sim::SimulatedCamera> sim_camera_;
  std::unique_ptr<mapping::VisualMapPerception> perception_;
  std::unique_ptr<control::NodeServoController> controller_;
  /// Localisation: the map pose from odometry, corrected by the perception's PnP fixes.
  estimation::OdometryWithFixes fixes_{config_.fix_gain};
  std::vector<std::pair<double, int>> target_log_;  ///< (t, target node) at each change
};

}  // namespace visnav::systems
