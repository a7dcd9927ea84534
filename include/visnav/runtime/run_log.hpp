#pragma once
// Everything a run records, step by step, and the metrics computed from it.
#include <Eigen/Core>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "visnav/geometry/pose2.hpp"
#include "visnav/robot/diff_drive.hpp"
#include "visnav/runtime/runner.hpp"

namespace visnav::runtime {

struct RunLog {
  std::vector<double> t;
  std::vector<geometry::Pose2> truth;
  std::vector<geometry::Pose2> odometry;
  std::vector<geometry::Twist2> desired;
  std::vector<geometry::Twist2> commanded;
  std::vector<robot::WheelSpeeds> wheels;  ///< commanded wheel speeds (eq. (2.13) inverted)
  std::vector<std::string> phase;
  std::vector<bool> valid;                           ///< observation valid this step
  std::vector<std::vector<Eigen::Vector2d>> points;  ///< current image points (may be empty)
  std::vector<double> feature_error_px;              ///< NaN when not measured
  std::vector<std::map<std::string, double>> diagnostics;
  std::map<std::string, std::vector<double>> stage_ms;      ///< wall time per stage
  std::map<std::string, std::vector<double>> stage_cpu_ms;  ///< control thread CPU per stage
  std::vector<double> frame_ms;

  /// Appends one step of the loop.
  void add(const StepRecord& rec, const robot::DiffDriveParams& drive);
  std::size_t size() const { return t.size(); }
};

/// Path length of the true trajectory (falls back to odometry when there is no truth).
double path_length(const RunLog& log);

/// The timing block of metrics.json: frame median/p99 and per stage.
nlohmann::json timing_json(const RunLog& log);

}  // namespace visnav::runtime
