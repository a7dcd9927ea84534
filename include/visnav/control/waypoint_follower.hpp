#pragma once
// Pure pursuit along a polyline of waypoints (Coulter, "Implementation of the Pure Pursuit Path
// Tracking Algorithm", CMU-RI-TR-92-01): steer on the arc through the point one look-ahead
// distance further along the path, omega = v kappa with kappa = 2 y_L / L^2 (y_L: that point's
// lateral offset in the robot frame, L: its distance). The stereo mapping system drives its route
// with it on the loop's estimate (odometry); it ignores the observation.
#include <vector>

#include "visnav/control/controller.hpp"

namespace visnav::control {

/// Phases of the follower: along the route, turning on the spot towards it, slowing down for the
/// last waypoint, arrived.
enum class WaypointPhase { kFollow, kTurn, kApproach, kArrived };
std::string_view to_string(WaypointPhase phase);

class WaypointFollower : public Controller {
 public:
  struct Options {
    double lookahead_m = 0.8;
    double max_v = 0.4;      ///< m/s
    double max_omega = 0.8;  ///< rad/s; v is lowered so that |v kappa| stays below it
    /// Slow down on the last stretch: v <= approach_gain * distance to the last waypoint.
    double approach_gain = 0.8;
    /// The look-ahead point this far behind the robot's side (|bearing| above): turn on the spot.
    double turn_in_place_rad = 1.2;
    double goal_tolerance_m = 0.15;  ///< converged within this distance of the last waypoint
    void validate() const;
  };

  /// waypoints: at least two, consecutive ones distinct.
  WaypointFollower(std::vector<Eigen::Vector2d> waypoints, const Options& options);

  ControlOutput step(const vision::Observation& observation, const estimation::Estimate& estimate,
                     double t) override;

  const std::vector<Eigen::Vector2d>& waypoints() const { return waypoints_; }
  /// Distance along the path of the robot's projection on it (monotonic).
  double progress_m() const { return progress_m_; }
  double length_m() const { return cumulative_.back(); }
  /// The point `s` metres along the path (clamped to its ends).
  Eigen::Vector2d point_at(double s) const;

 private:
  /// Projection of p on the path near the current progress; returns its arc length.
  double project(const Eigen::Vector2d& p) const;

  std::vector<Eigen::Vector2d> waypoints_;
  std::vector<double> cumulative_;  ///< arc length at each waypoint
  Options options_;
  double progress_m_ = 0.0;
  bool done_ = false;
};

}  // namespace visnav::control
