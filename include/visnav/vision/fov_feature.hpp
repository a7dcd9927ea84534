#pragma once
// Perception of the FOV-constrained IBVS (docs/fov-optimal-paths.md, "Closed loop"): one feature,
// the centre of a colour square (the intersection of its diagonals, the exact image of the
// square's centre), found in every frame; and once, at the start, Omega — the heading change
// from the current view to the goal view — from the planar-motion fundamental matrix of SIFT
// matches between the current image and the goal image (robust, 3-point samples).
#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <optional>

#include "visnav/vision/colour_target.hpp"
#include "visnav/vision/features.hpp"
#include "visnav/vision/matching.hpp"
#include "visnav/vision/observation.hpp"
#include "visnav/vision/robust.hpp"

namespace visnav::vision {

/// The payload of the loop's Observation for the FOV-constrained IBVS.
struct FovFeatureObservation {
  Eigen::Vector2d pixel{0, 0};   ///< the feature (pixels)
  std::optional<double> omega;   ///< heading change to the goal view (rad), last measured
  int omega_inliers = 0;         ///< F inliers of that measurement
  bool omega_fresh = false;      ///< Omega was measured on this frame (not carried over)
};

struct FovFeatureOptions {
  ColourTargetOptions target;
  FeatureOptions features;
  MatchOptions matching;
  RobustOptions robust;
  int min_inliers = 20;  ///< fewer F inliers: Omega is not measured (tried again next frame)
  /// Omega is measured again every this many frames after the first measurement (0: only once).
  int omega_every_frames = 0;
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();  ///< calibration of the frames
};

/// The image of the centre of the colour square: its diagonals' intersection.
Eigen::Vector2d colour_target_centre(const ColourTargetResult& target);

/// Omega from matched features of two images (current, goal): nullopt with fewer than
/// `min_inliers` inliers of the planar-motion F.
struct OmegaMeasurement {
  std::optional<double> omega;
  int matches = 0;
  int inliers = 0;
};
OmegaMeasurement measure_omega(const Features& current, const Features& goal,
                               const FovFeatureOptions& options);

class FovFeaturePerception : public Perception {
 public:
  /// Finds the feature and the scene features in the goal image; visnav::Error when the colour
  /// square is not seen there.
  FovFeaturePerception(FovFeatureOptions options, const cv::Mat& goal_image);
  Observation process(const camera::Frame& frame) override;
  /// The feature in the goal image (pixels): the desired image.
  const Eigen::Vector2d& desired_pixel() const { return desired_; }

 private:
  FovFeatureOptions options_;
  FeatureExtractor extractor_;
  Features goal_features_;
  Eigen::Vector2d desired_{0, 0};
  ColourTargetBuffers buffers_;
  OmegaMeasurement omega_;
  int frames_since_omega_ = 0;
};

}  // namespace visnav::vision
