#pragma once
// What the PBVS systems share (docs/pbvs-fov.md). Localisation in the goal frame from features
// of known height: the goal image fixes the frame (the features' goal-frame positions at their
// heights, the paper's 0.2 m prior, then the goal image as a measurement), least squares (1.5)
// on the first frame with two features starts the FeatureEkf, which then predicts from the
// odometry and updates from the pixels. And the run's field-of-view and EKF metrics and plots.
// Used by pbvs-fov / pbvs-single-law (four posters) and by ibvs-colour's PBVS phase (the colour
// square's corners).
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "visnav/app/run_log.hpp"
#include "visnav/app/scenario.hpp"
#include "visnav/control/pbvs_fov.hpp"
#include "visnav/core/config.hpp"
#include "visnav/estimation/estimate.hpp"
#include "visnav/estimation/feature_ekf.hpp"

namespace visnav::app {

class GoalFrameLocalisation {
 public:
  /// `heights`: each feature's known height; `goal_pixels`: the features in the goal image (each
  /// must be seen and give a depth, else visnav::Error naming `scenario`).
  GoalFrameLocalisation(const estimation::FeatureEkfOptions& options,
                        const geometry::Pose2& world_T_goal, const std::vector<double>& heights,
                        const std::vector<std::optional<Eigen::Vector2d>>& goal_pixels,
                        const std::string& scenario);

  /// The loop's estimate (world frame; landmarks: the features' ground positions): invalid until
  /// a frame shows two features, then least squares once, then EKF predict / update. `pixels`:
  /// one per feature (std::nullopt: not seen). `truth` (world_T_robot) and `t` are only logged.
  estimation::Estimate estimate(const std::vector<std::optional<Eigen::Vector2d>>& pixels,
                                const geometry::Pose2& odometry, const geometry::Pose2& truth,
                                double t);

  struct Sample {
    double t = 0.0;
    geometry::Pose2 estimate;  ///< goal frame
    Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
    geometry::Pose2 truth;  ///< goal frame
    double nees = 0.0;
  };
  const std::vector<Sample>& log() const { return log_; }
  bool localised() const { return localised_; }
  /// metrics.json's `ekf` section: nees_mean, updates, gated, final_position_error_m.
  nlohmann::json metrics() const;
  /// ekf_position_error and ekf_heading_error (with +-3 sigma).
  std::vector<std::pair<std::string, std::string>> plots() const;

 private:
  geometry::Pose2 world_T_goal_;
  std::vector<double> heights_;
  std::optional<estimation::FeatureEkf> ekf_;
  bool localised_ = false;
  geometry::Pose2 last_odometry_;
  int gated_ = 0;
  std::vector<Sample> log_;
};

/// The true field of view along a run: per log step the worst |bearing| (1.8) of the features
/// (world ground positions) from the camera (`robot_T_camera`: its ground pose on the robot).
struct FovSummary {
  double max_bearing_rad = 0.0;
  int violations = 0;  ///< steps with some feature outside `half_fov_rad`
};
FovSummary fov_summary(const RunLog& log, const geometry::Pose2& robot_T_camera,
                       const std::vector<Eigen::Vector2d>& features, double half_fov_rad);
/// metrics.json's `fov` section.
nlohmann::json fov_metrics(const FovSummary& fov, const control::PbvsFovController::Options& o,
                           int switches);

/// The PBVS plots: pbvs_path (true and estimated path, the FOV cone where the law switched, the
/// features) and fov_bearing (each feature's true bearing with +-Delta, +-Delta_j).
std::vector<std::pair<std::string, std::string>> pbvs_plots(
    const RunLog& log, const control::PbvsFovController::Options& o,
    const std::vector<Eigen::Vector2d>& features, const GoalFrameLocalisation* localisation);

/// The PBVS keys of a controller section (lambda, half_fov_deg, threshold_deg, dead_zone_m,
/// heading_tolerance_deg, max_v, max_omega, lookahead_s, ekf: {...}; docs/pbvs-fov.md), for the
/// caller's check_keys.
const std::vector<std::string>& pbvs_option_keys();
/// Reads those keys of `n` (not checking others) into the controller's and the EKF's options.
void parse_pbvs_options(const ConfigNode& n, control::PbvsFovController::Options& o,
                        estimation::FeatureEkfOptions& e);
/// What the scenario's camera and robot give: the mount, the camera model, the axle and the
/// odometry noise; then validates both (visnav::Error naming the bad field).
void complete_pbvs_options(const Scenario& s, control::PbvsFovController::Options& o,
                           estimation::FeatureEkfOptions& e);

/// The ground pose of a camera mount on the robot: its position and the heading of its optical
/// axis (for the horizontal bearing (1.8)).
geometry::Pose2 ground_mount(const Eigen::Isometry3d& robot_T_camera);

}  // namespace visnav::app
