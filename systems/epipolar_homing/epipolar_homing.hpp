#pragma once
// The teach-by-showing homing of "Nonholonomic epipolar visual servoing" assembled for
// simulation: a textured scene of planes, the reference image (or ideal points) taken at the
// goal, epipolar perception (point or image mode), the epipolar controller and the safety filter.
// Scenario sections `perception` and `controller` are read strictly by the key tables in
// epipolar_homing.cpp (`visnav schema epipolar-homing` lists them).
#include <memory>
#include <nlohmann/json.hpp>

#include "systems/runtime_names.hpp"
#include "visnav/control/epipolar.hpp"
#include "visnav/core/rng.hpp"
#include "visnav/sim/renderer.hpp"
#include "visnav/sim/simulated_camera.hpp"
#include "visnav/sim/simulated_robot.hpp"
#include "visnav/vision/epipolar_perception.hpp"

namespace visnav::systems {

struct EpipolarConfig {
  std::string mode = "images";  ///< images | points
  int num_points = 300;         ///< point mode: points sampled on the scene's planes
  double point_noise_px = 1.0;  ///< point mode: Gaussian noise of the projections
  double outlier_fraction = 0.0;
  vision::FeatureOptions features;
  vision::MatchOptions matching;
  vision::EpipolarTrackingOptions tracking;  ///< image mode: KLT between re-detections
  vision::EpipolarMeasureOptions measure;    ///< `assumed` = the calibration the system believes
  geometry::Pose2 goal{0.0, 0.0, 0.0};
  control::EpipolarController::Options controller;
};

/// Parses the `perception` and `controller` sections of an epipolar-homing scenario.
EpipolarConfig parse_epipolar_config(const Scenario& scenario);

/// The epipolar controller of the scenario's config.
std::unique_ptr<control::EpipolarController> make_epipolar_controller(const Scenario& scenario);

/// Image mode on real or rendered frames: features of the goal image, mutual matching (or KLT
/// tracking), MAPSAC epipoles, and the controller.
/// `outliers`: the simulated run's injected outlier matches (none on real frames).
SystemParts make_epipolar_image_parts(const Scenario& scenario, const cv::Mat& goal_image,
                                      const vision::MatchOutliers& outliers = {});

/// The registry entry of system `epipolar-homing`.
SystemInfo epipolar_homing_system();

class EpipolarPipeline : public SimulatedPipeline {
 public:
  explicit EpipolarPipeline(const Scenario& scenario);
  EpipolarPipeline(const EpipolarPipeline&) = delete;
  EpipolarPipeline& operator=(const EpipolarPipeline&) = delete;

  Loop loop() override;
  const std::vector<Eigen::Vector2d>& desired_pixels() const override {
    return parts_.desired_pixels;
  }
  geometry::Pose2 goal_pose() const override { return config_.goal; }
  nlohmann::json metrics(const RunResult& run, const RunLog& log) const override;
  /// Epipoles against time with their desired trajectories (the paper's Fig. 6 and 7), feature
  /// scale and image rotation of the last metre, with the phases as bands.
  std::vector<std::pair<std::string, std::string>> extra_plots(const RunLog& log) const override;

  const EpipolarConfig& config() const { return config_; }

 private:
  EpipolarConfig config_;
  std::unique_ptr<camera::CameraSource> camera_source_;
  SystemParts parts_;
};

}  // namespace visnav::systems
