#include "visnav/estimation/goal_frame_localisation.hpp"

#include <algorithm>

#include "visnav/core/error.hpp"
#include "visnav/estimation/known_height.hpp"

namespace visnav::estimation {

using geometry::Pose2;

GoalFrameLocalisation::GoalFrameLocalisation(
    const FeatureEkfOptions& options, const Pose2& world_T_goal, const std::vector<double>& heights,
    const std::vector<std::optional<Eigen::Vector2d>>& goal_pixels, const std::string& scenario)
    : world_T_goal_(world_T_goal), heights_(heights) {
  require(goal_pixels.size() == heights.size(), "scenario '{}': {} goal pixels for {} features",
          scenario, goal_pixels.size(), heights.size());
  // The features' goal-frame positions: the goal image's pixels at the known heights (the
  // paper's prior of about 20 cm around them), then the goal image as a measurement.
  std::vector<GroundFeature> initial;
  for (std::size_t i = 0; i < heights.size(); ++i) {
    require(goal_pixels[i].has_value(), "scenario '{}': feature {} is not seen in the goal image",
            scenario, i);
    const auto p =
        point_at_known_height(options.camera, options.robot_T_camera, *goal_pixels[i], heights[i]);
    require(p.has_value(), "scenario '{}': feature {} at the camera's height gives no depth",
            scenario, i);
    initial.push_back({p->head<2>(), heights[i]});
    goal_points_.push_back(p->head<2>());
  }
  ekf_.emplace(options, Pose2{}, initial);
  ekf_->update_from_goal(goal_pixels);
}

Estimate GoalFrameLocalisation::estimate(const std::vector<std::optional<Eigen::Vector2d>>& pixels,
                                         const Pose2& odometry, const Pose2& truth, double t) {
  const std::size_t n = heights_.size();
  const bool seen = pixels.size() == n;
  if (!localised_) {
    // Least squares (1.5) on the first frame with enough features starts the filter.
    if (!seen) return {};
    std::vector<Eigen::Vector2d> goal_points, robot_points;
    for (std::size_t i = 0; i < n; ++i) {
      if (!pixels[i]) continue;
      const auto p = point_at_known_height(ekf_->options().camera, ekf_->options().robot_T_camera,
                                           *pixels[i], heights_[i]);
      if (!p) continue;
      goal_points.push_back(ekf_->feature(i).position);
      robot_points.push_back(p->head<2>());
    }
    if (robot_points.size() < 2) return {};
    ekf_->reset_pose(localise_least_squares(goal_points, robot_points).pose);
    localised_ = true;
  } else {
    const Eigen::Vector2d arcs =
        wheel_arcs(last_odometry_, odometry, ekf_->options().axle_length_m);
    ekf_->predict(arcs[0], arcs[1]);
  }
  last_odometry_ = odometry;
  if (seen) gated_ += ekf_->update(pixels).gated;

  Sample sample;
  sample.t = t;
  sample.estimate = ekf_->pose();
  sample.covariance = ekf_->pose_covariance();
  sample.truth = world_T_goal_.inverse() * truth;
  sample.nees = pose_nees(sample.estimate, sample.covariance, sample.truth);
  if (seen) {
    std::vector<Eigen::Vector2d> goal_points, robot_points;
    for (std::size_t i = 0; i < n; ++i) {
      if (!pixels[i]) continue;
      const auto p = point_at_known_height(ekf_->options().camera, ekf_->options().robot_T_camera,
                                           *pixels[i], heights_[i]);
      if (!p) continue;
      goal_points.push_back(goal_points_[i]);
      robot_points.push_back(p->head<2>());
    }
    if (robot_points.size() >= 4) {
      try {
        sample.least_squares = localise_least_squares(goal_points, robot_points).pose;
      } catch (const Error&) {  // degenerate pixels: this frame has no least squares (logged only)
      }
    }
  }
  log_.push_back(sample);

  Estimate e;
  e.pose = world_T_goal_ * sample.estimate;
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  R.topLeftCorner<2, 2>() = world_T_goal_.rotation();
  e.covariance = R * sample.covariance * R.transpose();
  e.valid = true;
  for (std::size_t i = 0; i < n; ++i)
    e.landmarks.push_back(world_T_goal_ * ekf_->feature(i).position);
  return e;
}

nlohmann::json GoalFrameLocalisation::metrics() const {
  double nees_sum = 0.0;
  for (const auto& s : log_) nees_sum += s.nees;
  const Sample* last = log_.empty() ? nullptr : &log_.back();
  std::vector<double> ekf_errors, ls_errors;
  for (const auto& s : log_) {
    ekf_errors.push_back(geometry::position_distance(s.estimate, s.truth));
    if (s.least_squares)
      ls_errors.push_back(geometry::position_distance(*s.least_squares, s.truth));
  }
  auto median = [](std::vector<double> v) {
    if (v.empty()) return nlohmann::json(nullptr);
    std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
    return nlohmann::json(v[v.size() / 2]);
  };
  return {{"nees_mean",
           log_.empty() ? nlohmann::json(nullptr) : nlohmann::json(nees_sum / log_.size())},
          {"updates", log_.size()},
          {"gated", gated_},
          {"final_position_error_m",
           last ? nlohmann::json(geometry::position_distance(last->estimate, last->truth))
                : nlohmann::json(nullptr)},
          {"position_error_median_m", median(ekf_errors)},
          {"least_squares_position_error_median_m", median(ls_errors)},
          {"least_squares_frames", ls_errors.size()}};
}

}  // namespace visnav::estimation
