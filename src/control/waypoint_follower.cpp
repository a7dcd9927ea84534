#include "visnav/control/waypoint_follower.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "visnav/core/error.hpp"

namespace visnav::control {

void WaypointFollower::Options::validate() const {
  require(std::isfinite(lookahead_m) && lookahead_m > 0.0,
          "waypoint follower: lookahead_m {} "
          "must be > 0",
          lookahead_m);
  require(max_v > 0.0 && max_omega > 0.0 && approach_gain > 0.0,
          "waypoint follower: max_v, max_omega and approach_gain must be > 0");
  require(turn_in_place_rad > 0.0 && turn_in_place_rad <= M_PI,
          "waypoint follower: turn_in_place_rad must be in (0, pi]");
  require(goal_tolerance_m > 0.0, "waypoint follower: goal_tolerance_m must be > 0");
}

WaypointFollower::WaypointFollower(std::vector<Eigen::Vector2d> waypoints, const Options& options)
    : waypoints_(std::move(waypoints)), options_(options) {
  options_.validate();
  require(waypoints_.size() >= 2, "waypoint follower: need at least 2 waypoints, got {}",
          waypoints_.size());
  cumulative_.push_back(0.0);
  for (std::size_t i = 1; i < waypoints_.size(); ++i) {
    const double d = (waypoints_[i] - waypoints_[i - 1]).norm();
    require(std::isfinite(d) && d > 1e-6,
            "waypoint follower: waypoints {} and {} coincide or are "
            "not finite",
            i - 1, i);
    cumulative_.push_back(cumulative_.back() + d);
  }
}

Eigen::Vector2d WaypointFollower::point_at(double s) const {
  if (s <= 0.0) return waypoints_.front();
  if (s >= length_m()) return waypoints_.back();
  const auto it = std::upper_bound(cumulative_.begin(), cumulative_.end(), s);
  const std::size_t i = static_cast<std::size_t>(it - cumulative_.begin());  // s in segment i-1
  const double a = (s - cumulative_[i - 1]) / (cumulative_[i] - cumulative_[i - 1]);
  return waypoints_[i - 1] + a * (waypoints_[i] - waypoints_[i - 1]);
}

double WaypointFollower::project(const Eigen::Vector2d& p) const {
  // Only segments from the current progress to a little beyond the look-ahead: a path that
  // comes back near itself must not make the projection jump ahead.
  const double window = progress_m_ + 2.0 * options_.lookahead_m + 1.0;
  std::size_t i = static_cast<std::size_t>(
      std::upper_bound(cumulative_.begin(), cumulative_.end(), progress_m_) - cumulative_.begin());
  i = std::max<std::size_t>(1, std::min(i, waypoints_.size() - 1));
  double best = std::numeric_limits<double>::infinity(), best_s = progress_m_;
  for (; i < waypoints_.size() && cumulative_[i - 1] <= window; ++i) {
    const Eigen::Vector2d a = waypoints_[i - 1], ab = waypoints_[i] - a;
    const double len = cumulative_[i] - cumulative_[i - 1];
    const double u = std::clamp((p - a).dot(ab) / (len * len), 0.0, 1.0);
    const double d = (a + u * ab - p).squaredNorm();
    if (d < best) {
      best = d;
      best_s = cumulative_[i - 1] + u * len;
    }
  }
  return best_s;
}

std::string_view to_string(WaypointPhase phase) {
  switch (phase) {
    case WaypointPhase::kFollow:
      return "follow";
    case WaypointPhase::kTurn:
      return "turn";
    case WaypointPhase::kApproach:
      return "approach";
    case WaypointPhase::kArrived:
      return "arrived";
  }
  return "unknown";
}

ControlOutput WaypointFollower::step(const vision::Observation&,
                                     const estimation::Estimate& estimate, double) {
  ControlOutput out;
  const geometry::Pose2& pose = estimate.pose;
  const Eigen::Vector2d p = pose.translation();
  const double to_goal = (waypoints_.back() - p).norm();
  progress_m_ = std::max(progress_m_, project(p));
  out.diagnostics = {{"progress_m", progress_m_}, {"distance_to_goal_m", to_goal}};
  if (done_ ||
      (to_goal <= options_.goal_tolerance_m && progress_m_ >= length_m() - options_.lookahead_m)) {
    done_ = true;
    out.phase = to_string(WaypointPhase::kArrived);
    out.status = Status::kConverged;
    return out;
  }
  // The look-ahead point in the robot frame; near the end it is the last waypoint itself.
  const Eigen::Vector2d target = point_at(progress_m_ + options_.lookahead_m);
  const Eigen::Vector2d local = pose.inverse() * target;
  const double L2 = std::max(local.squaredNorm(), 1e-9);
  const double bearing = std::atan2(local.y(), local.x());
  out.diagnostics.push_back({"lateral_m", local.y()});
  out.diagnostics.push_back({"bearing_deg", bearing * 180.0 / M_PI});
  if (std::abs(bearing) > options_.turn_in_place_rad) {
    out.phase = to_string(WaypointPhase::kTurn);
    out.twist = {0.0, std::copysign(options_.max_omega, bearing)};
    return out;
  }
  const double kappa = 2.0 * local.y() / L2;
  const bool approaching = progress_m_ + options_.lookahead_m >= length_m();
  double v = options_.max_v;
  if (approaching) v = std::min(v, options_.approach_gain * to_goal);
  // Keep the curvature: lower v rather than saturate omega alone (which would leave the arc).
  if (std::abs(v * kappa) > options_.max_omega) v = options_.max_omega / std::abs(kappa);
  out.phase = to_string(approaching ? WaypointPhase::kApproach : WaypointPhase::kFollow);
  out.twist = {v, v * kappa};
  out.diagnostics.push_back({"curvature", kappa});
  return out;
}

}  // namespace visnav::control
