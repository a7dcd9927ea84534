#pragma once
// Localisation in the goal frame from features of known height ("Unicycle-like Robots with
// Eye-In-Hand Monocular Cameras: from PBVS Towards IBVS", section 1.3; docs/pbvs-fov.md): the
// goal image fixes the frame (the features' goal-frame positions at their heights, the paper's
// 0.2 m prior, then the goal image as a measurement); least squares (1.5) on the first frame with
// two features starts the FeatureEkf, which then predicts from the odometry and updates from the
// pixels. Used by pbvs-fov / pbvs-single-law (four posters) and by ibvs-colour's PBVS phase (the
// colour square's corners).
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "visnav/estimation/estimate.hpp"
#include "visnav/estimation/feature_ekf.hpp"

namespace visnav::estimation {

class GoalFrameLocalisation {
 public:
  /// `heights`: each feature's known height; `goal_pixels`: the features in the goal image (each
  /// must be seen and give a depth, else visnav::Error naming `scenario`).
  GoalFrameLocalisation(const FeatureEkfOptions& options, const geometry::Pose2& world_T_goal,
                        const std::vector<double>& heights,
                        const std::vector<std::optional<Eigen::Vector2d>>& goal_pixels,
                        const std::string& scenario);

  /// The loop's estimate (world frame; landmarks: the features' ground positions): invalid until
  /// a frame shows two features, then least squares once, then EKF predict / update. `pixels`:
  /// one per feature (std::nullopt: not seen). `truth` (world_T_robot) and `t` are only logged.
  Estimate estimate(const std::vector<std::optional<Eigen::Vector2d>>& pixels,
                    const geometry::Pose2& odometry, const geometry::Pose2& truth, double t);

  struct Sample {
    double t = 0.0;
    geometry::Pose2 estimate;  ///< goal frame
    Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
    geometry::Pose2 truth;  ///< goal frame
    double nees = 0.0;
    /// The static least squares (1.5) from the same pixels on the goal image's feature
    /// positions, when at least four features are seen (the paper's n >= 4): logged only, for
    /// the paper's "the EKF outperforms the least mean squares approach".
    std::optional<geometry::Pose2> least_squares;
  };
  const std::vector<Sample>& log() const { return log_; }
  bool localised() const { return localised_; }
  /// metrics.json's `ekf` section: nees_mean, updates, gated, final_position_error_m, and the
  /// median position errors of the EKF and of the least squares over the run.
  nlohmann::json metrics() const;

 private:
  geometry::Pose2 world_T_goal_;
  std::vector<double> heights_;
  std::optional<FeatureEkf> ekf_;
  std::vector<Eigen::Vector2d> goal_points_;  ///< the features from the goal image (goal frame)
  bool localised_ = false;
  geometry::Pose2 last_odometry_;
  int gated_ = 0;
  std::vector<Sample> log_;
};

}  // namespace visnav::estimation
