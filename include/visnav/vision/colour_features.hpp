#pragma once
// Several colour posters as point features (the PBVS system's "four features from the scene"):
// each poster is found by its own HSV range (vision::detect_colour_target), and its feature is
// the intersection of the square's diagonals, which is the image of the square's centre under
// any perspective (the centroid of the corners is not).
#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "visnav/vision/colour_target.hpp"
#include "visnav/vision/observation.hpp"

namespace visnav::vision {

/// The image of a square's centre: where the diagonals TL-BR and TR-BL cross (std::nullopt when
/// they are parallel).
std::optional<Eigen::Vector2d> diagonal_intersection(const std::array<Eigen::Vector2d, 4>& corners);

/// Observation::payload of ColourFeaturesPerception: one pixel per feature, in the order of the
/// options, std::nullopt where that feature was not found.
struct ColourFeatures {
  std::vector<std::optional<Eigen::Vector2d>> pixels;
  std::vector<std::string> status;  ///< the detector's status per feature ("ok", "target lost: ...")
  int found = 0;
};

/// Observation::points: the found features' pixels (in feature order, missing ones left out);
/// valid when at least `min_features` are found. Diagnostics: features_found.
class ColourFeaturesPerception : public Perception {
 public:
  ColourFeaturesPerception(std::vector<ColourTargetOptions> features, int min_features);
  Observation process(const camera::Frame& frame) override;
  /// The features of one image (e.g. the goal image).
  ColourFeatures detect(const cv::Mat& bgr);

 private:
  std::vector<ColourTargetOptions> features_;
  int min_features_;
  ColourTargetBuffers buffers_;
};

}  // namespace visnav::vision
