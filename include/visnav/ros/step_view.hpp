#pragma once
// One loop step as the ROS layer sees it. The ROS 1 message headers do not compile as C++20
// (they use std::allocator<void>::rebind, removed in C++20), so the files that include them are
// compiled as C++17 and see only plain C++17 headers: this struct, filled from a
// runtime::StepRecord by step_view() (step_record.hpp, C++20), is their window on the loop.
#include <Eigen/Core>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "visnav/camera/frame.hpp"
#include "visnav/geometry/pose2.hpp"

namespace visnav::ros1 {

struct StepView {
  double t = 0.0;                            ///< loop time, seconds
  const camera::Frame* frame = nullptr;      ///< the step's frame, if one arrived
  geometry::Pose2 odometry;                  ///< the robot's own estimate
  geometry::Twist2 commanded;                ///< after the safety filter
  std::optional<geometry::Pose2> true_pose;  ///< simulation only
  bool watchdog = false;
  bool observation_valid = false;
  std::string perception_status;        ///< "ok", "target lost", ...
  std::string phase, status;            ///< the controller's
  std::vector<Eigen::Vector2d> points;  ///< observed image points, pixels
  std::vector<double> depths;           ///< their depths when measured
  std::optional<double> epipole_u;      ///< current-image epipole (epipolar homing), pixels
  std::vector<std::pair<std::string, double>> perception_diagnostics, control_diagnostics, stage_ms;
  cv::Mat view;  ///< the annotated camera view (runtime::annotate_view); empty: none
};

}  // namespace visnav::ros1
