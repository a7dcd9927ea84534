#pragma once
// From a grid path to a path a unicycle can follow ("Stereo-Based Visual Navigation ...",
// section 4: the A* path smoothed by a B-spline, then tracked): line-of-sight pruning of the grid
// path (or vertices at a fixed spacing), a clamped cubic B-spline through the kept vertices as
// control points, checked against the costmap sample by sample; where the curve enters a
// forbidden cell the grid path's own cells in that stretch are added as control points (pulling
// the curve back onto the path) and the check repeats. If that does not converge the polyline of
// the control points is returned (free by construction when pruned; with a fixed spacing, free
// unless the grid path turns sharply between two of them).
// Then a time law: speed limited by v_max, the lateral acceleration on the curvature, and the
// longitudinal acceleration at both ends.
#include <Eigen/Core>
#include <vector>

#include "visnav/geometry/pose2.hpp"
#include "visnav/planning/grid_planner.hpp"

namespace visnav::planning {

/// True if the straight segment a-b crosses only allowed cells (sampled at a quarter cell).
bool segment_is_free(const Costmap& map, const Eigen::Vector2d& a, const Eigen::Vector2d& b);

/// The fewest vertices of `path.points` such that consecutive ones see each other (greedy,
/// furthest visible vertex first); the first and last points are kept.
std::vector<Eigen::Vector2d> prune_path(const Costmap& map, const GridPath& path);

struct SmoothingOptions {
  double sample_step_m = 0.02;  ///< arc-length spacing of the output samples
  int max_refinements = 20;     ///< control-point insertions before falling back to the polyline
  /// 0: control points are the line-of-sight pruned vertices (the shortest smooth path, which
  /// cuts across the free space). > 0: grid path vertices every this many metres of arc, so the
  /// curve follows the A* path itself, e.g. the middle line the inflation cost puts in a corridor.
  double control_spacing_m = 0.0;
  void validate() const;
};

struct SmoothPath {
  std::vector<geometry::Pose2> samples;  ///< (x, y, tangent heading), every sample_step_m
  std::vector<double> curvature;         ///< 1/m, signed (left positive), per sample
  std::vector<Eigen::Vector2d> control_points;
  double length_m = 0.0;
  bool spline = true;      ///< false: the pruned polyline was returned (the spline kept colliding)
  int refinements = 0;
  double min_clearance_m = 0.0;  ///< over the samples, from the costmap's distance field
};

SmoothPath smooth_path(const Costmap& map, const GridPath& path,
                       const SmoothingOptions& options = {});

/// A point of the timed reference: pose, speed and turn rate.
struct ReferenceState {
  geometry::Pose2 pose;
  double v = 0.0;
  double omega = 0.0;
  double s = 0.0;  ///< arc length (m)
};

struct SpeedProfileOptions {
  double max_speed = 0.4;             ///< m/s
  double max_accel = 0.5;             ///< m/s^2, start and stop
  double max_lateral_accel = 0.4;     ///< m/s^2: v <= sqrt(a_lat / |kappa|)
  void validate() const;
};

/// A time-parameterised path: the reference the tracking controller follows.
class TimedPath {
 public:
  TimedPath(const SmoothPath& path, const SpeedProfileOptions& options = {});
  double duration() const { return times_.empty() ? 0.0 : times_.back(); }
  /// The reference at time t (clamped to [0, duration]; at the end v = omega = 0).
  ReferenceState at(double t) const;
  const std::vector<double>& speeds() const { return speeds_; }

 private:
  std::vector<geometry::Pose2> poses_;
  std::vector<double> curvature_, speeds_, times_, s_;
};

}  // namespace visnav::planning
