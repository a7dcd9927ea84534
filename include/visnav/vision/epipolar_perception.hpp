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
#include <future>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "visnav/camera/pinhole.hpp"
#include "visnav/core/rng.hpp"
#include "visnav/vision/features.hpp"
#include "visnav/vision/matching.hpp"
#include "visnav/vision/observation.hpp"
#include "visnav/vision/outliers.hpp"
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
  /// Injected wrong correspondences (faults.outlier_match_fraction): this frame's reference
  /// points of that fraction swapped; the swapped ones are reported consistent (their tracks
  /// are not to blame).
  MatchOutliers outliers;
};

/// From correspondences (current, reference) to an EpipolarObservation. `consistent`
/// (optional) receives, per correspondence, 1 if it is an inlier of F or of H (the pairs the
/// scale is fitted on); it is left empty when neither model could be estimated.
EpipolarObservation measure_epipolar(std::span<const Eigen::Vector2d> x_cur,
                                     std::span<const Eigen::Vector2d> x_ref,
                                     const EpipolarMeasureOptions& options,
                                     std::span<const float> scores = {},
                                     std::vector<std::uint8_t>* consistent = nullptr);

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

/// Frame-to-frame tracking of the matched current points (image mode). Each track is a current
/// point followed by pyramidal Lucas-Kanade (forward-backward check) that keeps its reference
/// point. Two ways of getting tracks:
/// - synchronous (`asynchronous = false`): features are detected and matched against the
///   reference in process() on the first frame, every `redetect_every` frames and when fewer than
///   `min_tracks` tracks survive; the new matches replace the tracks.
/// - asynchronous (the default): detection and matching run in a worker thread on a copy of the
///   frame; process() only tracks, merges finished detections and measures. A detection started
///   at frame k (counted in process() calls) merges at frame k + `latency_frames`: its points are
///   carried from frame k to the current frame by one KLT step and replenish the tracks (a track
///   with the same reference point is re-anchored, the rest are added). A fixed latency makes a
///   run reproducible whatever the threads' timing: if the worker is late, process() waits for
///   it (in simulation the loop runs faster than real time; with a real camera at 10 Hz a 2-frame
///   latency leaves 200 ms for a 60 ms detection). `latency_frames = 0` merges a detection at the
///   first frame it is ready instead: never waits, but runs are not reproducible.
/// In both ways, `epipolar_filter` removes the tracks that are inliers of neither the F nor the
/// H estimated from the tracks (drifted or wrongly matched tracks) in `filter_strikes` frames in
/// a row: one wrong F would otherwise drop the correct tracks and carry itself into the next
/// frames.
struct EpipolarTrackingOptions {
  bool enabled = false;          ///< false: detect and match every frame in process()
  bool asynchronous = true;      ///< detection in a worker thread (see above)
  int latency_frames = 2;        ///< asynchronous: frames from a detection's start to its merge
  int redetect_every = 10;       ///< frames between detection starts (>= 1)
  int min_tracks = 60;           ///< detect as soon as possible when fewer tracks survive
  bool epipolar_filter = true;   ///< drop tracks inconsistent with both F and H
  int filter_strikes = 2;        ///< ... in this many frames in a row (>= 1)
  /// Asynchronous: at most this many tracks (the oldest go first: a younger track has drifted
  /// less); KLT's cost grows with them (~25 us per track per frame at 320x240).
  int max_tracks = 120;
  /// Asynchronous: matches a detection hands over, reference points not tracked at its start
  /// first (best descriptor distance first), then re-anchors of the oldest tracks; at least
  /// max_tracks minus the live tracks. Bounds the merge frame's extra KLT.
  int merge_budget = 40;
  int window_px = 21;            ///< KLT window side
  int pyramid_levels = 3;        ///< KLT pyramid levels above the image
  double max_fb_error_px = 1.0;  ///< forward-backward round-trip error allowed
  int max_iterations = 20;       ///< KLT iterations per level
  /// Tests only: called in the worker on each detection's matches (current points in the
  /// detection's frame), before they are handed over: a sleep shows that results do not depend
  /// on the worker's timing, corrupted matches exercise the epipolar filter.
  std::function<void(std::vector<cv::Point2f>& cur, std::vector<cv::Point2f>& ref)> worker_hook;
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
  ~EpipolarImagePerception() override;
  EpipolarImagePerception(const EpipolarImagePerception&) = delete;
  EpipolarImagePerception& operator=(const EpipolarImagePerception&) = delete;
  Observation process(const camera::Frame& frame) override;
  std::optional<double> last_wait_ms() const override;
  int reference_feature_count() const { return static_cast<int>(ref_.keypoints.size()); }
  /// Stage times of the last process() call, milliseconds. Asynchronous: features and matching
  /// are the worker's times of the detection merged in this call (0 when none merged).
  double last_features_ms() const { return features_ms_; }
  double last_matching_ms() const { return matching_ms_; }
  double last_geometry_ms() const { return geometry_ms_; }
  /// Whether the last process() call detected (synchronous) or merged a detection
  /// (asynchronous), and the number of live tracks after it.
  bool last_detected() const { return detected_; }
  int track_count() const { return static_cast<int>(tracks_.size()); }
  /// Live tracks: current and reference points (current image at the last process() call).
  struct Track {
    cv::Point2f cur, ref;
    int ref_index = -1;  ///< reference keypoint
    float score = 0.0f;  ///< descriptor distance of the match that started it
    std::int64_t born = 0;  ///< frame (process() call) its point was detected in
    int strikes = 0;        ///< frames in a row inconsistent with both F and H
  };
  const std::vector<Track>& tracks() const { return tracks_; }
  /// Forgets the tracks and any detection in flight: the next frame detects (e.g. after a jump in
  /// the image sequence).
  void reset_tracks();

 private:
  /// A detection: input frame (grey) and its pyramid, output matches; owned by the worker while
  /// in flight, by process() otherwise (the future's get() orders the two).
  struct Detection {
    cv::Mat gray;
    std::vector<cv::Mat> pyramid;
    std::vector<Track> found;
    std::vector<std::int64_t> tracked_born;  ///< per reference point at the start; -1: untracked
    int budget = 0;
    double features_ms = 0, matching_ms = 0;
    std::int64_t merge_at = 0;
  };
  void detect(const cv::Mat& gray, std::vector<Track>& out, double& features_ms,
              double& matching_ms);
  void run_worker();
  void track(const std::vector<cv::Mat>& from, std::vector<Track>& tracks);
  void process_synchronous(const cv::Mat& gray);
  void process_asynchronous(const cv::Mat& gray);
  void merge(std::vector<Track>& found);
  void drop_inconsistent(const std::vector<std::uint8_t>& consistent);
  void wait_pending();

  Options options_;
  FeatureExtractor extractor_;  ///< after construction used only by whoever detects
  Features ref_;
  cv::Mat match_work_;
  std::vector<Eigen::Vector2d> x_cur_, x_ref_;
  std::vector<float> scores_;
  std::vector<std::uint8_t> consistent_;
  double features_ms_ = 0, matching_ms_ = 0, geometry_ms_ = 0, wait_ms_ = 0;
  // Tracking state, reused across frames.
  bool detected_ = false;
  std::int64_t frame_count_ = 0;   ///< process() calls with tracking
  std::int64_t last_start_ = -1;   ///< frame the last detection started (or ran)
  cv::Mat gray_;
  std::vector<cv::Mat> prev_pyr_, cur_pyr_;
  std::vector<Track> tracks_;
  std::vector<cv::Point2f> from_pts_, next_pts_, back_pts_;
  std::vector<float> err_;
  std::vector<std::uint8_t> status_, back_status_;
  Detection job_;
  std::future<void> pending_;  ///< the detection in flight (asynchronous)
};

}  // namespace visnav::vision
