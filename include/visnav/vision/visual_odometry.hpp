#pragma once
// Stereo visual odometry for "Stereo-Based Visual Navigation of Mobile Robots in Unknown
// Environments" (section 3.2). As in the paper: corner features with bucketing (Fig. 4: the image
// is cut into rectangles that each keep at most a fixed number of features), matched circularly
// across left/right and previous/current, with RANSAC outlier rejection. Two motion estimators
// share that front end, the prediction and the accumulation (VisualOdometryOptions::estimator):
// - kReprojection (ours, the default): the stereo reprojection error of the previous frame's
//   triangulated points in the current left and right images minimised by Gauss-Newton (the
//   libviso2 formulation), seeded by the constant-velocity prediction or P3P-RANSAC, the pose
//   covariance from the normal equations, each residual weighted by its covariance (current pixel
//   noise plus the previous frame's triangulation noise);
// - kTrifocalIspkf (the paper's, after Kitt et al. 2010; trifocal.hpp): the previous matches
//   transferred into the current images by the two trifocal tensors T_L and T_R of eqs. (2)-(3),
//   the motion estimated from them by an iterated sigma-point Kalman filter with the
//   constant-velocity prediction as prior, RANSAC on samples of three features.
#include <Eigen/Geometry>
#include <limits>
#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>
#include <vector>

#include "visnav/vision/outliers.hpp"
#include "visnav/vision/stereo.hpp"
#include "visnav/vision/trifocal.hpp"

namespace visnav::vision {

using Matrix6d = Eigen::Matrix<double, 6, 6>;

/// How the motion is estimated from the circular matches (see the top of this file).
enum class MotionEstimator { kReprojection, kTrifocalIspkf };

struct VisualOdometryOptions {
  StereoGeometry geometry;  ///< rectified rig (focal, baseline, principal point)
  int bucket_cols = 10;     ///< bucketing grid (Fig. 4)
  int bucket_rows = 8;
  int features_per_bucket = 6;
  int fast_threshold = 12;
  double max_disparity = 96.0;  ///< stereo search range (pixels)
  double min_disparity = 0.5;   ///< farther points carry no translation information
  double max_row_error_px = 1.5;
  int max_descriptor_distance = 64;  ///< Hamming (ORB, 256 bits)
  double max_flow_px = 120.0;        ///< temporal search radius
  int ransac_iterations = 150;
  double ransac_threshold_px = 2.0;
  int gauss_newton_iterations = 8;
  /// Feature localisation noise assumed for the covariance, which propagates it through both the
  /// current observations and the previous frame's triangulation of the points.
  /// 0.75 px: the value that makes the NEES consistent on Monte-Carlo runs of the rendered
  /// outdoor scene (seeds 100..111), checked on disjoint runs by the sim tests.
  double pixel_sigma_px = 0.75;
  /// Widen the covariance by the a-posteriori variance factor (whitened chi2 / (3n - 6)) when
  /// the residuals are larger than pixel_sigma_px explains.
  bool residual_sigma = true;
  /// A step whose Gauss-Newton information matrix is rank deficient or has a condition number
  /// above this is rejected (its inverse would be a meaningless covariance).
  double max_condition = 1e12;
  /// Test the constant-velocity prediction first: if it already explains this fraction of the
  /// matches (stereo reprojection error within 3 ransac_threshold_px), Gauss-Newton starts from it
  /// and RANSAC is skipped. 0 disables (always RANSAC).
  double seed_inlier_fraction = 0.6;
  int min_inliers = 12;
  /// A failed step (a blurred or noisy pair) does not become the reference: the next pairs are
  /// matched against the last good frame, for up to this many frames (1: always the previous).
  int max_reference_gap = 4;
  /// Each previous feature is searched within max_flow_px of its predicted pixel (the
  /// constant-velocity motion applied to its point) as well as of its old pixel: a turn across
  /// dropped frames moves the image farther than max_flow_px (0.6 rad/s over six frames at 5 Hz
  /// is ~290 px at f = 400 px). false: the old pixel only.
  bool guided_matching = true;
  /// Injected wrong temporal matches (faults.outlier_match_fraction): a previous point paired
  /// with another match's current left and right pixels.
  MatchOutliers outliers;
  MotionEstimator estimator = MotionEstimator::kReprojection;
  /// kTrifocalIspkf: the prior's standard deviation per axis of translation and rotation around
  /// the constant-velocity prediction, and the filter's iterations (TrifocalIspkfOptions). The
  /// pixel noise, RANSAC iterations and threshold, min_inliers, max_condition and residual_sigma
  /// above apply to it too; seed_inlier_fraction and gauss_newton_iterations do not.
  double ispkf_prior_sigma_m = 0.1;
  double ispkf_prior_sigma_rad = 0.05;
  int ispkf_iterations = 8;
  void validate() const;
};

struct VisualOdometryStep {
  bool ok = false;  ///< false on the first frame and when too few inliers were found
  /// Motion of this frame: prev_T_curr (current left optical frame in the previous frame's).
  Eigen::Isometry3d prev_T_curr = Eigen::Isometry3d::Identity();
  /// Covariance of the motion as a 6-vector (translation, rotation) perturbation on the right.
  Matrix6d covariance = Matrix6d::Identity();
  int features = 0;  ///< stereo-matched features in the current frame
  int matches = 0;   ///< circular matches with the previous frame
  int inliers = 0;
  double rms_px = 0.0;     ///< reprojection (or transfer) RMS of the inliers after the estimate
  bool seeded = false;     ///< Gauss-Newton started from the constant-velocity prediction
  double condition = 0.0;  ///< condition number of the information matrix (0: not computed)
  /// The frame was refused: its stamp is not newer than the last frame's (a stale frame
  /// re-delivered by a latency spike). Nothing changed; ok is false.
  bool stale = false;
};

/// State across frames: the previous frame's features and the accumulated pose.
class StereoVisualOdometry {
 public:
  explicit StereoVisualOdometry(const VisualOdometryOptions& options);

  /// Processes a rectified pair (grey or BGR 8-bit). If the motion cannot be estimated, the pose
  /// keeps a constant-velocity prediction and step.ok is false. With the frames' capture stamps
  /// (seconds) the prediction is constant in time, so it spans dropped frames, and a frame no
  /// newer than the last one is refused (step.stale); without them (NaN) it is per frame.
  const VisualOdometryStep& process(const cv::Mat& left, const cv::Mat& right,
                                    double stamp = std::numeric_limits<double>::quiet_NaN());

  /// world_T_camera with world = the first frame's left optical frame.
  const Eigen::Isometry3d& pose() const { return pose_; }
  /// Accumulated covariance of pose() (first-order propagation of the steps).
  const Matrix6d& pose_covariance() const { return pose_cov_; }
  const VisualOdometryOptions& options() const { return options_; }
  int frames() const { return frames_; }
  void reset();

 private:
  struct FrameFeatures {
    std::vector<cv::Point2f> left, right;  ///< stereo-matched, sub-pixel
    cv::Mat desc_left, desc_right;         ///< ORB descriptors, one row per feature
    std::vector<Eigen::Vector3d> points;   ///< triangulated by eq. (1), left optical frame
  };
  void extract(const cv::Mat& left, const cv::Mat& right, FrameFeatures& out);
  void detect(const cv::Mat& grey, std::vector<cv::KeyPoint>& kps);
  // process()'s steps.
  struct Matches;  // the previous frame's points matched in the current pair
  /// curr_T_prev: the predicted motion, for the guided search.
  Matches match_previous(const Eigen::Isometry3d& curr_T_prev) const;
  /// Matches whose stereo reprojection error under T is within gate x the RANSAC threshold.
  void stereo_inliers(const Matches& m, const Eigen::Isometry3d& T, std::vector<int>& out,
                      double gate = 1.0) const;
  /// curr_T_prev from the matches, if one is found and well conditioned.
  bool estimate_motion(const Matches& m, Eigen::Isometry3d& curr_T_prev);
  /// The seed (T, the prediction, if it explains enough matches) or RANSAC's pose, and inliers.
  bool initial_pose(const Matches& m, Eigen::Isometry3d& T, std::vector<int>& inl);
  /// Gauss-Newton from T on the inliers, the condition check and the covariance.
  bool refine_motion(const Matches& m, Eigen::Isometry3d& T, std::vector<int>& inl,
                     Eigen::Isometry3d& curr_T_prev);
  /// kTrifocalIspkf: RANSAC-ISPKF on the trifocal transfer from the prediction curr_T_prev.
  bool trifocal_motion(const Matches& m, Eigen::Isometry3d& curr_T_prev);
  /// The step's motion (ref_T_curr if ok, else the prediction) into the pose and covariance.
  void accumulate(bool ok, const Eigen::Isometry3d& curr_T_ref);
  /// ref_T_curr predicted at constant velocity over the frames (or the time) since the reference.
  Eigen::Isometry3d predict(double stamp) const;

  VisualOdometryOptions options_;
  cv::Ptr<cv::FastFeatureDetector> fast_;
  cv::Ptr<cv::ORB> orb_;
  cv::Mat grey_l_, grey_r_;
  std::vector<cv::KeyPoint> kps_, kps_l_, kps_r_;
  FrameFeatures prev_, curr_;
  bool has_prev_ = false;
  Eigen::Isometry3d pose_ = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d last_motion_ = Eigen::Isometry3d::Identity();
  Matrix6d pose_cov_ = Matrix6d::Zero();
  /// prev_ is the reference frame: the last good one, reference_gap_ frames ago, at this pose.
  Eigen::Isometry3d reference_pose_ = Eigen::Isometry3d::Identity();
  Matrix6d reference_cov_ = Matrix6d::Zero();
  int reference_gap_ = 1;
  double reference_stamp_ = std::numeric_limits<double>::quiet_NaN();
  double last_stamp_ = std::numeric_limits<double>::quiet_NaN();  ///< of the last frame processed
  double last_motion_dt_ = std::numeric_limits<double>::quiet_NaN();  ///< time last_motion_ spans
  VisualOdometryStep step_;
  int frames_ = 0;
};

/// NEES of the three planar degrees of freedom of the optical frame (x, z and the rotation about
/// y) of an estimated world_T_camera against the truth in the same world frame, given the 6x6
/// covariance of the estimate (translation, rotation perturbation on the right, as
/// StereoVisualOdometry::pose_covariance). Consistent estimates average 3.
double planar_pose_nees(const Eigen::Isometry3d& estimate, const Eigen::Isometry3d& truth,
                        const Matrix6d& covariance);

/// Gauss-Newton refinement of curr_T_prev on the stereo reprojection error of points (previous
/// left frame) observed at left / right pixels of the current pair. Returns the RMS error (px);
/// J^T J (6x6, before scaling by sigma^-2) in *information if given. Exposed for tests.
double refine_stereo_pose(const std::vector<Eigen::Vector3d>& points,
                          const std::vector<cv::Point2f>& left,
                          const std::vector<cv::Point2f>& right, const StereoGeometry& geometry,
                          int iterations, Eigen::Isometry3d& curr_T_prev,
                          Matrix6d* information = nullptr);

}  // namespace visnav::vision
