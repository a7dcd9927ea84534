#pragma once
// Perception of the FOV-constrained IBVS (docs/fov-optimal-paths.md, "Closed loop"): one feature,
// the centre of a colour square (the intersection of its diagonals, the exact image of the
// square's centre) or, as the chapter tracks it (section 1.4.2), a SIFT keypoint matched to the
// goal image in every frame; and Omega — the heading change from the current view to the goal
// view — from the fundamental matrix of SIFT matches between the current image and the goal
// image: planar motion (3-point samples, ours) or the general F of the chapter (section 1.4.1:
// at least eight points, 7-point MAPSAC, its rotation from the decomposed essential matrix).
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

/// How Omega is estimated from the matches.
enum class OmegaModel {
  kPlanar,   ///< F constrained to planar motion, 3-point samples (ours)
  kGeneral,  ///< the general F (>= 8 points, the chapter), Omega its rotation about the vertical
};

/// Which image point is the tracked feature.
enum class FovFeatureSource {
  kColourSquare,  ///< the centre of the colour square, detected in every frame (ours)
  /// The goal image's SIFT keypoint nearest the square's centre (the square only chooses it, in
  /// the goal image), matched by its descriptor in every frame (the chapter's SIFT feature).
  kSift,
};

struct FovFeatureOptions {
  OmegaModel omega_model = OmegaModel::kPlanar;
  FovFeatureSource source = FovFeatureSource::kColourSquare;
  /// kSift: the match must be within this of the last position (pixels, one more gate per
  /// frame lost since): a jump is a mismatch.
  double track_gate_px = 40.0;
  double track_ratio = 0.8;  ///< kSift: Lowe's ratio of the tracked feature's match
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
  /// kSift: the tracked feature in this frame's features, or nullopt (no match, or a jump).
  std::optional<Eigen::Vector2d> track(const Features& current, Observation& obs);
  /// kSift: the feature carried from the last frame by optical flow, or nullopt.
  std::optional<Eigen::Vector2d> flow(const cv::Mat& gray);

  FovFeatureOptions options_;
  FeatureExtractor extractor_;
  Features goal_features_;
  Eigen::Vector2d desired_{0, 0};
  cv::Mat tracked_descriptor_;          ///< kSift: the feature's descriptor in the goal image
  std::optional<Eigen::Vector2d> last_;  ///< kSift: where it was last matched
  int frames_lost_ = 0;                  ///< kSift: frames since then
  bool recognised_ = false;              ///< kSift: this frame's pixel is SIFT's
  cv::Mat last_gray_;                    ///< kSift: the last frame, for the optical flow
  ColourTargetBuffers buffers_;
  OmegaMeasurement omega_;
  int frames_since_omega_ = 0;
};

}  // namespace visnav::vision
