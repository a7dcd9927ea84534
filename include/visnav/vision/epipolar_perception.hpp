#pragma once
// Perception of the teach-by-showing epipolar homing ("Nonholonomic epipolar visual servoing",
// sections III and VI): correspondences between the current image and the reference image taken
// at the goal, robust F by MAPSAC, both epipoles, H and GRIC, plus our "last metre" measurement
// (the scale and rotation of the matched features relative to the reference image).
// Two feature modes share the estimation: ideal projected 3-D points with Gaussian noise (the
// paper's simulations) and rendered images (features, mutual matching).
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "visnav/camera/pinhole.hpp"
#include "visnav/core/rng.hpp"
#include "visnav/vision/features.hpp"
#include "visnav/vision/matching.hpp"
#include "visnav/vision/observation.hpp"
#include "visnav/vision/two_view.hpp"

namespace visnav::vision {

/// What the epipolar controller consumes for one frame: the payload of the loop's Observation.
struct EpipolarObservation {
  bool valid = false;  ///< enough matches and a usable estimate
  std::string status = "no frame";
  int matches = 0;
  int inliers = 0;           ///< F inliers
  bool epipoles_ok = false;  ///< F estimated and both epipoles finite
  double e_c_u = 0.0;        ///< current-image epipole, u pixel (absolute)
  double e_c_v = 0.0;
  double e_t_u = 0.0;  ///< target (reference) image epipole, u pixel (absolute)
  double e_t_v = 0.0;
  double conditioning = 0.0;  ///< Epipoles::conditioning
  bool prefers_h = false;     ///< GRIC(H) < GRIC(F)
  double gric_f = 0.0;
  double gric_h = 0.0;
  /// Similarity of the matched features to the reference after de-rotating the current points by
  /// `rotation`: derot(x_cur) - c = scale * (x_ref - c - (0, shift_v)), c the assumed principal
  /// point. scale < 1: the camera is behind the reference position.
  bool scale_ok = false;
  double scale = 0.0;
  double scale_mad = 0.0;  ///< robust spread of the per-pair scale ratios
  /// Camera yaw relative to the reference (radians, REP-103 sign: positive = turned left).
  double rotation = 0.0;
  double shift_v = 0.0;
};

/// Makes `e` the payload of `obs` (with its valid flag and status) and logs its values as
/// diagnostics (for the run's CSV and plots; the controller reads the payload).
void to_observation(const EpipolarObservation& e, Observation& obs);

/// The last-metre measurement: rotation about the camera's vertical axis and the scale of the
/// current features relative to the reference, by alternating de-rotation and a robust scale
/// fit. `K` is the assumed calibration. Needs >= 6 correspondences.
struct ScaleRotation {
  bool ok = false;
  double scale = 1.0;
  double scale_mad = 0.0;
  double rotation = 0.0;
  double shift_v = 0.0;
};
ScaleRotation estimate_scale_rotation(const Eigen::Matrix3d& K,
                                      std::span<const Eigen::Vector2d> x_cur,
                                      std::span<const Eigen::Vector2d> x_ref, int iterations = 4);

/// Maps a current pixel into the image of a camera at the same centre turned by -rotation
/// (i.e. into the reference orientation), with calibration K.
Eigen::Vector2d derotate_pixel(const Eigen::Matrix3d& K, const Eigen::Vector2d& px,
                               double rotation);

struct EpipolarMeasureOptions {
  int min_matches = 12;
  TwoViewOptions two_view;
  /// Assumed calibration (wrong on purpose in the calibration-error scenarios).
  camera::Intrinsics assumed{300.0, 300.0, 159.5, 119.5, 320, 240};
};

/// From correspondences (current, reference) to an EpipolarObservation.
EpipolarObservation measure_epipolar(std::span<const Eigen::Vector2d> x_cur,
                                     std::span<const Eigen::Vector2d> x_ref,
                                     const EpipolarMeasureOptions& options,
                                     std::span<const float> scores = {});

/// Point mode: a fixed set of 3-D points, projected ideally into the current camera with
/// Gaussian pixel noise and matched by index to their (noisy) projections in the reference view.
class EpipolarPointPerception : public Perception {
 public:
  struct Options {
    double noise_px = 1.0;
    double outlier_fraction = 0.0;  ///< fraction of matches replaced by random pixels
    EpipolarMeasureOptions measure;
  };
  /// `world_T_camera` gives the true current camera pose at capture time; `reference_pose` is
  /// world_T_camera at the goal. Points outside either image or behind a camera are not used.
  EpipolarPointPerception(std::vector<Eigen::Vector3d> points, const camera::PinholeCamera& camera,
                          const Eigen::Isometry3d& reference_pose,
                          std::function<Eigen::Isometry3d()> world_T_camera, const Options& options,
                          Rng rng);
  Observation process(const camera::Frame& frame) override;
  const std::vector<Eigen::Vector2d>& reference_pixels() const { return ref_px_; }

 private:
  std::vector<Eigen::Vector3d> points_;
  camera::PinholeCamera camera_;
  std::function<Eigen::Isometry3d()> world_T_camera_;
  Options options_;
  Rng rng_;
  std::vector<Eigen::Vector2d> ref_px_;
  std::vector<std::uint8_t> ref_visible_;
  std::vector<Eigen::Vector2d> x_cur_, x_ref_;
};

/// Frame-to-frame tracking of the matched current points (image mode): features are detected and
/// matched against the reference only on the first frame, every `redetect_every` frames and when
/// fewer than `min_tracks` tracks survive; in between, the current points are tracked by
/// pyramidal Lucas-Kanade with a forward-backward check, each track keeping its reference point.
struct EpipolarTrackingOptions {
  bool enabled = false;          ///< false: detect and match every frame (the default)
  int redetect_every = 10;       ///< frames between detections (>= 1; 1 = every frame)
  int min_tracks = 60;           ///< re-detect when fewer tracks survive
  int window_px = 21;            ///< KLT window side
  int pyramid_levels = 3;        ///< KLT pyramid levels above the image
  double max_fb_error_px = 1.0;  ///< forward-backward round-trip error allowed
  int max_iterations = 20;       ///< KLT iterations per level
};

/// Image mode: reference features computed once from the goal image; per frame: features,
/// mutual matching against the reference (or KLT tracking of the matched points, see
/// EpipolarTrackingOptions), then measure_epipolar.
class EpipolarImagePerception : public Perception {
 public:
  struct Options {
    FeatureOptions features;
    MatchOptions matching;
    EpipolarMeasureOptions measure;
    EpipolarTrackingOptions tracking;
  };
  EpipolarImagePerception(const cv::Mat& reference_image, const Options& options);
  Observation process(const camera::Frame& frame) override;
  int reference_feature_count() const { return static_cast<int>(ref_.keypoints.size()); }
  /// Stage times of the last process() call, milliseconds.
  double last_features_ms() const { return features_ms_; }
  double last_matching_ms() const { return matching_ms_; }
  double last_geometry_ms() const { return geometry_ms_; }
  /// Tracking mode: whether the last process() call detected (rather than tracked), and the
  /// number of live tracks after it.
  bool last_detected() const { return detected_; }
  int track_count() const { return static_cast<int>(track_cur_.size()); }
  /// Forgets the tracks: the next frame detects (e.g. after a jump in the image sequence).
  void reset_tracks();

 private:
  void detect_and_match(const cv::Mat& image);
  void track(const cv::Mat& gray);

  Options options_;
  FeatureExtractor extractor_;
  Features ref_;
  cv::Mat match_work_;
  std::vector<Eigen::Vector2d> x_cur_, x_ref_;
  std::vector<float> scores_;
  double features_ms_ = 0, matching_ms_ = 0, geometry_ms_ = 0;
  // Tracking state, reused across frames.
  bool detected_ = false;
  int frames_since_detect_ = 0;
  cv::Mat gray_;
  std::vector<cv::Mat> prev_pyr_, cur_pyr_;
  std::vector<cv::Point2f> track_cur_, track_ref_, next_pts_, back_pts_;
  std::vector<float> track_score_, err_;
  std::vector<std::uint8_t> status_, back_status_;
};

}  // namespace visnav::vision
