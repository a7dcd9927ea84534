#pragma once
// System `fov-path-ibvs` (docs/fov-optimal-paths.md, "Closed loop"): the shortest FOV-constrained
// path planned at the start from what the camera sees, tracked by IBVS on the image path
// (control/fov_ibvs.hpp). What the robot knows: the feature's height above its camera, the goal
// image (taught by showing), and the calibration; Omega comes from the fundamental matrix
// between the first frame and the goal image; the feature is found in every rendered frame.
// Scenario sections `perception` and `controller` are read strictly by the key tables in
// fov_path_ibvs.cpp (`visnav schema fov-path-ibvs` lists them).
#include <memory>
#include <nlohmann/json.hpp>

#include "systems/runtime_names.hpp"
#include "visnav/control/fov_ibvs.hpp"
#include "visnav/sim/simulated_camera.hpp"
#include "visnav/vision/fov_feature.hpp"

namespace visnav::systems {

struct FovPathPerceptionConfig {
  double hue_lo = 45, hue_hi = 75;  ///< OpenCV hue (0..180) of the colour square
  double min_saturation = 120, min_value = 60;
  int min_area_px = 12;
  int max_features = 1500;  ///< SIFT, for Omega
  double contrast_threshold = 0.02;
  double ratio = 0.9;
  int min_inliers = 20;
  int omega_every_frames = 5;  ///< Omega measured again while driving (0: once, at the start)
  vision::OmegaModel omega_model = vision::OmegaModel::kPlanar;  ///< F of Omega
  vision::FovFeatureSource feature = vision::FovFeatureSource::kColourSquare;  ///< the tracked one
};

struct FovPathControllerConfig {
  geometry::Pose2 goal{2.0, 0.0, 0.0};  ///< pose at which the goal image is taken
  double feature_height_m = 0.25;       ///< the feature above the optical centre (known)
  double plan_half_fov_deg = 22.0;      ///< Delta of the plan, inside the camera's half view
  /// The controller's gains, switch and convergence thresholds and Omega timeout (keys); its
  /// model, principal point, desired pixel, plan_half_fov_rad and limits are set at assembly.
  control::FovIbvsOptions ibvs;
  /// Success also needs the true final pose within these of the goal: one feature's pixel fixes
  /// only two of the pose's three coordinates, so the pixel criterion cannot see an error of Omega.
};

struct FovPathIbvsConfig {
  FovPathPerceptionConfig perception;
  FovPathControllerConfig controller;
};

FovPathIbvsConfig parse_fov_path_ibvs_config(const Scenario& scenario);

/// The registry entry of system `fov-path-ibvs`.
SystemInfo fov_path_ibvs_system();

class FovPathIbvsPipeline : public SimulatedPipeline {
 public:
  explicit FovPathIbvsPipeline(const Scenario& scenario);
  FovPathIbvsPipeline(const FovPathIbvsPipeline&) = delete;
  FovPathIbvsPipeline& operator=(const FovPathIbvsPipeline&) = delete;

  Loop loop() override;
  const std::vector<Eigen::Vector2d>& desired_pixels() const override {
    return parts_.desired_pixels;
  }
  geometry::Pose2 goal_pose() const override { return config_.controller.goal; }
  nlohmann::json metrics(const RunResult& run, const RunLog& log) const override;
  std::vector<std::pair<std::string, std::string>> extra_plots(const RunLog& log) const override;

 private:
  /// The planned path in the world frame (drawn from the true start pose: plots only).
  std::vector<Eigen::Vector3d> planned_world_path() const;

  FovPathIbvsConfig config_;
  std::unique_ptr<sim::SimulatedCamera> sim_camera_;
  SystemParts parts_;
  const control::FovIbvsController* controller_ = nullptr;
  Eigen::Vector3d feature_world_{0, 0, 0};  ///< the poster's centre (metrics only)
};

}  // namespace visnav::systems
