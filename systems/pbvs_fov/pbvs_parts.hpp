#pragma once
// What the PBVS systems share (docs/pbvs-fov.md): the PBVS keys of a controller section, the
// run's field-of-view and EKF metrics and plots, around the goal-frame localisation
// (estimation/goal_frame_localisation.hpp). Used by pbvs-fov / pbvs-single-law (four posters)
// and by ibvs-colour's PBVS phase (the colour square's corners).
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "systems/runtime_names.hpp"
#include "visnav/control/pbvs_fov.hpp"
#include "visnav/core/config.hpp"
#include "visnav/estimation/estimate.hpp"
#include "visnav/estimation/feature_ekf.hpp"
#include "visnav/estimation/goal_frame_localisation.hpp"

namespace visnav::systems {

using estimation::GoalFrameLocalisation;

/// The EKF's plots: ekf_position_error and ekf_heading_error (goal frame, with +-3 sigma).
std::vector<std::pair<std::string, std::string>> ekf_plots(
    const GoalFrameLocalisation& localisation);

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

/// The PBVS law's keys of a controller section (lambda, half_fov_deg, threshold_deg,
/// dead_zone_m, heading_tolerance_deg, max_v, max_omega, lookahead_s; docs/pbvs-fov.md).
const ConfigTable<control::PbvsFovController::Options>& pbvs_law_keys();
/// The feature EKF's keys (a controller's `ekf` section).
const ConfigTable<estimation::FeatureEkfOptions>& ekf_keys();
/// visnav::Error unless `hsv` = [h_lo, s_lo, v_lo, h_hi, s_hi, v_hi] lies in OpenCV's ranges
/// (H 0..180, S and V 0..255); `node` names where it came from.
void require_hsv(const ConfigNode& node, const std::array<double, 6>& hsv);
/// What the scenario's camera and robot give: the mount, the camera model, the axle and the
/// odometry noise; then validates both (visnav::Error naming the bad field).
void complete_pbvs_options(const Scenario& s, control::PbvsFovController::Options& o,
                           estimation::FeatureEkfOptions& e);

/// The ground pose of a camera mount on the robot: its position and the heading of its optical
/// axis (for the horizontal bearing (1.8)).
geometry::Pose2 ground_mount(const Eigen::Isometry3d& robot_T_camera);

}  // namespace visnav::systems
