#pragma once
// The PBVS system of "Unicycle-like Robots with Eye-In-Hand Monocular Cameras: from PBVS Towards
// IBVS" (section 1.3): colour posters as features of known height, least-squares then EKF
// localisation in the goal frame, and the polar Lyapunov controller, switched to keep the
// features in view (`pbvs-fov`) or law (1.7) alone (`pbvs-single-law`). Simulation only: the
// EKF needs the odometry the loop hands to its estimate. Sections parsed strictly here
// by its key tables (docs/scenario-keys.md).
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>

#include "systems/pbvs_fov/pbvs_parts.hpp"
#include "systems/runtime_names.hpp"
#include "visnav/control/pbvs_fov.hpp"
#include "visnav/control/pbvs_ibvs.hpp"
#include "visnav/estimation/feature_ekf.hpp"
#include "visnav/sim/simulated_camera.hpp"
#include "visnav/vision/colour_features.hpp"

namespace visnav::systems {

struct PbvsFeatureConfig {
  std::array<double, 6> hsv{20, 120, 80, 40, 255, 255};  ///< [h_lo, s_lo, v_lo, h_hi, s_hi, v_hi]
  double height_m = 0.1;  ///< known height of the feature (the poster's centre) above the floor
};

struct PbvsConfig {
  std::vector<PbvsFeatureConfig> features;
  int min_area_px = 12;
  int min_features = 1;  ///< fewer found: the observation is invalid (the robot stops)
  control::PbvsFovController::Options controller;
  estimation::FeatureEkfOptions ekf;
  /// `finish: ibvs` (pbvs-fov's default): once the PBVS has converged in its dead zone on the
  /// goal's line, the set-point IBVS on the four features matches the goal image (the paper's
  /// "towards IBVS"; control/pbvs_ibvs.hpp, retreating when the PBVS converged beside the line).
  /// `none` (pbvs-single-law's): the PBVS alone, stopping at its dead zone's edge.
  bool finish_ibvs = false;
  /// The final phase: its IBVS law and retreat (the pbvs and the IBVS's camera, mount and
  /// desired points are filled by the pipeline).
  control::PbvsThenIbvsController::Options finish;
};

/// Parses the `perception` and `controller` sections of a pbvs scenario; `switching` is the
/// system's (pbvs-fov: true, pbvs-single-law: false).
PbvsConfig parse_pbvs_config(const Scenario& scenario, bool switching);

/// The registry entry of the PBVS pipeline: `pbvs-fov` (switching) or `pbvs-single-law` (law (1.7)
/// alone, systems/pbvs_single_law/).
SystemInfo pbvs_system(bool switching);
SystemInfo pbvs_fov_system();

class PbvsPipeline : public SimulatedPipeline {
 public:
  explicit PbvsPipeline(const Scenario& scenario);
  PbvsPipeline(const PbvsPipeline&) = delete;
  PbvsPipeline& operator=(const PbvsPipeline&) = delete;

  Loop loop() override;
  const std::vector<Eigen::Vector2d>& desired_pixels() const override { return desired_; }
  geometry::Pose2 goal_pose() const override { return config_.controller.goal; }
  nlohmann::json metrics(const RunResult& run, const RunLog& log) const override;
  std::vector<std::pair<std::string, std::string>> extra_plots(const RunLog& log) const override;

 private:
  /// The loop's estimate: least squares on the first frame, then EKF predict / update.
  estimation::Estimate estimate(const vision::Observation& observation,
                                const geometry::Pose2& odometry);
  PbvsConfig config_;
  std::unique_ptr<sim::SimulatedCamera> sim_camera_;
  std::vector<Eigen::Vector2d> desired_;
  std::vector<Eigen::Vector2d> true_features_;  ///< world, the posters' centres
  std::unique_ptr<vision::ColourFeaturesPerception> perception_;
  std::unique_ptr<control::Controller> controller_;
  /// One of the two, the other null: the PBVS alone, or the PBVS then IBVS (finish: ibvs).
  const control::PbvsFovController* pbvs_ = nullptr;
  const control::PbvsThenIbvsController* finish_ = nullptr;
  std::optional<GoalFrameLocalisation> localisation_;
};

}  // namespace visnav::systems
