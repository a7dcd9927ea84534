#pragma once
// The stereo exploration system of "Stereo-Based Visual Navigation of Mobile Robots in Unknown
// Environments" (sections 3-5): the stereo-mapping pipeline's perception (visual odometry, map)
// plus the searched object's detection, driven by control::ExplorationController (frontiers,
// A* with clearance, B-spline, backstepping) until the object is found in both images. The field
// (obstacle layout, ball position out of sight at the start) is generated from run.seed.
// Sections: `perception` (as stereo-mapping's) and `controller` (docs/scenario-keys.md).
#include <memory>

#include "systems/runtime_names.hpp"
#include "systems/stereo_mapping/stereo_mapping.hpp"
#include "visnav/control/exploration.hpp"

namespace visnav::systems {

struct StereoExplorationConfig {
  StereoMappingConfig stereo;  ///< the perception part
  control::ExplorationOptions exploration;
  vision::ObjectModelOptions object_model;  ///< the histogram learned from the sample
  vision::ObjectDetectionOptions detection;
  /// Field from the seed: outdoor.seed and the ball's position drawn from run.seed, the ball
  /// ball_range_m away from the start and at least ball_min_bearing_deg off its heading (out of
  /// the camera's view), at least 1.2 m from every obstacle.
  bool random_field = true;
  double ball_min_range_m = 5.0, ball_max_range_m = 9.0, ball_min_bearing_deg = 60.0;
  std::string object_sample;  ///< image file of the object; empty: rendered from 1.5 m
};

StereoExplorationConfig parse_stereo_exploration_config(const Scenario& scenario);
SystemInfo stereo_exploration_system();

class StereoExplorationPipeline : public StereoMappingPipeline {
 public:
  explicit StereoExplorationPipeline(const Scenario& scenario);
  Loop loop() override;
  geometry::Pose2 goal_pose() const override;
  nlohmann::json metrics(const RunResult& run, const RunLog& log) const override;
  std::vector<std::pair<std::string, std::string>> extra_plots(const RunLog& log) const override;
  const control::ExplorationController& controller() const { return *explorer_; }
  const cv::Mat& object_sample() const { return sample_; }

 private:
  /// The top view: map, frontier goals, planned and driven paths, the ball (true and found).
  std::string exploration_plot(const RunLog& log, const Eigen::Isometry3d& world_T_map) const;
  /// The last frame (the one that found the ball, when it was found) beside its disparity, as
  /// the paper's Fig. 11 shows them; empty if there is none.
  std::string last_frame_plot() const;
  /// The last local grid (ahead of the robot) with the planned path and the visual odometry's
  /// positions on it, as the paper's Fig. 11-B; empty if the last frame made no local grid.
  std::string local_map_plot() const;

  StereoExplorationConfig exploration_config_;
  cv::Mat sample_;
  std::unique_ptr<mapping::StereoExplorationPerception> exploration_perception_;
  std::unique_ptr<control::ExplorationController> explorer_;
};

}  // namespace visnav::systems
