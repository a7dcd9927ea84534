#pragma once
// The learned servo's perception ("Neural Network Vision-Based Visual Servoing and Navigation for
// KSU-IMR Mobile Robot Using Epipolar Geometry", section IV): two colour squares (A red, B blue)
// give 8 image points; their per-square depths come from the apparent size (under the assumed
// camera, for the analytic law) and the epipolar rotation to the goal view is measured on them
// (learning::epipolar_rotation). The observation's payload is a control::LearnedServoObservation.
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "visnav/camera/pinhole.hpp"
#include "visnav/vision/colour_target.hpp"
#include "visnav/vision/observation.hpp"

namespace visnav::learning {

/// The colour options of square 0 (A, red: H wraps at 0) or 1 (B, blue); the grass floor and
/// grey walls are neither.
vision::ColourTargetOptions servo_square_options(int square, int min_area_px);

/// Depth of each of the 8 corners (4 of square A, then 4 of B) from its square's apparent size
/// under intrinsics K.
std::vector<double> square_depths(const camera::Intrinsics& K,
                                  const std::vector<Eigen::Vector2d>& pixels, double side_m);

/// The 8 points, their per-square depths and the epipolar rotation to the goal view.
class LearnedServoPerception : public vision::Perception {
 public:
  LearnedServoPerception(int min_area_px, camera::Intrinsics assumed, double side_m);

  void set_goal(std::vector<Eigen::Vector2d> goal_pixels) { goal_ = std::move(goal_pixels); }

  /// Both squares' corners, or the status saying which is missing.
  std::optional<std::vector<Eigen::Vector2d>> detect(const cv::Mat& image, std::string& status);

  vision::Observation process(const camera::Frame& frame) override;

 private:
  std::array<vision::ColourTargetOptions, 2> options_;
  vision::ColourTargetBuffers buffers_;
  camera::Intrinsics assumed_;
  double side_m_;
  std::vector<Eigen::Vector2d> goal_;
};

}  // namespace visnav::learning
