#pragma once
// The stereo systems' perceptions ("Stereo-Based Visual Navigation of Mobile Robots in Unknown
// Environments", sections 3-5): a StereoMapper step on each frame's stereo pair (image = left,
// right = Frame::right), and for the exploration the object search on the same pair.
#include <opencv2/core.hpp>
#include <string>
#include <utility>
#include <vector>

#include "visnav/mapping/stereo_mapping.hpp"
#include "visnav/vision/object_search.hpp"
#include "visnav/vision/observation.hpp"

namespace visnav::mapping {

/// The per-step values the loop logs for a mapping step (stage times, odometry, plane); the
/// pipelines' metrics take their medians.
std::vector<std::pair<std::string, double>> stereo_mapping_diagnostics(
    const StereoMappingStep& step);

/// Perception for the loop: runs the mapper on each frame's stereo pair (image = left, right =
/// Frame::right). The observation is valid once the mapper has its world frame; its payload is
/// the step's StereoMappingStep (diagnostics carry a copy for the logs only).
class StereoMappingPerception : public vision::Perception {
 public:
  explicit StereoMappingPerception(StereoMapper& mapper) : mapper_(mapper) {}
  vision::Observation process(const camera::Frame& frame) override;

 private:
  StereoMapper& mapper_;
};

/// What the exploration's observations carry: the mapping step and the object detection.
struct ExplorationStep {
  StereoMappingStep mapping;
  vision::StereoObject object;  ///< in the left optical frame of this frame
};

/// The stereo exploration's perception: the mapper's step and the object search on the same pair;
/// its payload is an ExplorationStep.
class StereoExplorationPerception : public vision::Perception {
 public:
  StereoExplorationPerception(StereoMapper& mapper, vision::ObjectModel model,
                              vision::ObjectDetectionOptions detection)
      : mapper_(mapper), model_(std::move(model)), detection_(detection) {}
  vision::Observation process(const camera::Frame& frame) override;
  /// The last frame's left image, its disparity and the object search on it (for the report).
  const cv::Mat& last_left() const { return left_; }
  const cv::Mat& last_disparity() const { return disparity_; }
  const vision::StereoObject& last_object() const { return object_; }

 private:
  StereoMapper& mapper_;
  cv::Mat left_, disparity_;
  vision::StereoObject object_;
  vision::ObjectModel model_;
  vision::ObjectDetectionOptions detection_;
};

}  // namespace visnav::mapping
