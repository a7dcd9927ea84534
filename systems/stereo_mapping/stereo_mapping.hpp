#pragma once
// The stereo mapping system of "Stereo-Based Visual Navigation of Mobile Robots in Unknown
// Environments" (section 3) assembled for simulation: the outdoor scene (`world.type: outdoor`),
// a rectified stereo camera on the robot, mapping::StereoMapper as perception (odometry, ground
// plane, local grids, global map) and a pure-pursuit WaypointFollower driving a route along the
// scene's corridor on wheel odometry. Metrics: drift of the visual odometry against the true
// camera poses and the global map against the scene's true occupancy.
// Scenario sections `perception` and `controller` are read by its key tables
// (docs/scenario-keys.md).
#include <memory>
#include <nlohmann/json.hpp>
#include <vector>

#include "systems/runtime_names.hpp"
#include "visnav/control/waypoint_follower.hpp"
#include "visnav/core/rng.hpp"
#include "visnav/mapping/stereo_mapping.hpp"
#include "visnav/mapping/stereo_perception.hpp"
#include "visnav/sim/outdoor_scene.hpp"
#include "visnav/sim/outdoor_truth.hpp"
#include "visnav/sim/simulated_camera.hpp"
#include "visnav/vision/observation.hpp"

namespace visnav::systems {

struct StereoMappingConfig {
  /// The rig's geometry: `baseline_m` read into it, the rest from the camera.
  mapping::StereoMappingOptions mapping;
  /// Route: `corridor` (waypoints every spacing_m along the scene's corridor for length_m ahead
  /// of the start) or `waypoints` (the explicit list).
  std::string route = "corridor";
  double length_m = 20.0;
  double spacing_m = 1.0;
  std::vector<Eigen::Vector2d> waypoints;  ///< the route, world x y (filled for `corridor` too)
  control::WaypointFollower::Options follower;
};

/// Parses the `perception` and `controller` sections of a stereo-mapping scenario; the
/// corridor route needs the scene (scenario.world.outdoor) and the start.
StereoMappingConfig parse_stereo_mapping_config(const Scenario& scenario);
/// The keys of the `perception` section (shared by the systems built on this mapping).
const ConfigTable<StereoMappingConfig>& stereo_perception_keys();
/// Only the `perception` section and the rig (for systems that drive differently on the same
/// mapping, e.g. stereo-exploration); the route stays empty.
StereoMappingConfig parse_stereo_perception_config(const Scenario& scenario);
/// The rig from the scenario's camera, after `perception` was read into `config` (by
/// stereo_perception_keys or a table that includes them), then validated.
void finish_stereo_perception_config(const Scenario& scenario, StereoMappingConfig& config);

/// The registry entry of system `stereo-mapping` (simulation only: `visnav stereo --sequence`
/// maps a folder of real pairs with the same mapping::StereoMapper).
SystemInfo stereo_mapping_system();

class StereoMappingPipeline : public Pipeline {
 public:
  explicit StereoMappingPipeline(const Scenario& scenario);
  /// With the configuration given (a derived system's): without waypoints, no route follower is
  /// built and the derived class supplies the loop's perception and controller.
  StereoMappingPipeline(const Scenario& scenario, StereoMappingConfig config);
  StereoMappingPipeline(const StereoMappingPipeline&) = delete;
  StereoMappingPipeline& operator=(const StereoMappingPipeline&) = delete;

  Loop loop() override;
  const camera::PinholeCamera& camera_model() const override { return camera_; }
  const std::vector<Eigen::Vector2d>& desired_pixels() const override { return no_pixels_; }
  const cv::Mat& goal_image() const override { return no_image_; }
  const sim::World& world() const override { return scene_.world; }
  geometry::Pose2 goal_pose() const override;
  nlohmann::json metrics(const RunResult& run, const RunLog& log) const override;
  /// The global map with the true, visual-odometry and wheel-odometry paths, and the drift of
  /// both odometries against the distance travelled.
  std::vector<std::pair<std::string, std::string>> extra_plots(const RunLog& log) const override;

  const StereoMappingConfig& config() const { return config_; }
  const mapping::StereoMapper& mapper() const { return *mapper_; }
  const sim::OutdoorScene& scene() const { return scene_; }
  /// World pose of the left camera for a robot pose: the base stands on the scene's ground
  /// (pitched and rolled with it), the camera on its mount.
  Eigen::Isometry3d world_T_camera(const geometry::Pose2& robot) const override;

 protected:
  /// The true camera poses of the mapper's trajectory frames, and where the mapper's world
  /// frame truly lies (world_T_map); false before the mapper has a world frame.
  bool truth(std::vector<Eigen::Isometry3d>& true_cameras, Eigen::Isometry3d& world_T_map) const;

  Scenario scenario_;
  StereoMappingConfig config_;
  sim::OutdoorScene scene_;
  camera::PinholeCamera camera_;
  Rng rng_;
  SimulatedPlatform platform_;
  std::unique_ptr<sim::SimulatedStereoCamera> camera_source_;
  std::unique_ptr<mapping::StereoMapper> mapper_;
  std::unique_ptr<mapping::StereoMappingPerception> perception_;
  std::unique_ptr<control::WaypointFollower> controller_;
  std::unique_ptr<robot::SafetyFilter> safety_;
  std::vector<Eigen::Isometry3d> true_cameras_;  ///< per grabbed frame (frame index order)
  /// What the grabbed frames' true depth saw (the map's occlusion-aware truth): each frame is
  /// recorded when the next one is grabbed, the last one when the metrics are taken.
  void record_seen() const;
  mutable sim::SeenGround seen_;
  mutable std::size_t seen_frames_ = 0;
  std::vector<Eigen::Vector2d> no_pixels_;
  cv::Mat no_image_;
};

}  // namespace visnav::systems
