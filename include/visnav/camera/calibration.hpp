#pragma once
// Chessboard calibration of one camera and of a stereo rig (Zhang's method as implemented by
// OpenCV's calibrateCamera / stereoCalibrate), as in the calibration chapter (section 2.3) of
// "Set-Point Control of a Mobile Robot with Real-Time Visual Servoing" and the stereo rig of
// "Stereo-Based Visual Navigation of Mobile Robots in Unknown Environments" (section 2).
//
// Pipeline: findChessboardCorners -> cornerSubPix (11x11 window, as OpenCV's calibration sample)
// -> calibrateCamera with per-view RMS errors -> drop views whose error is far above the others'
// and recalibrate. For a rig: each camera alone, then stereoCalibrate with the intrinsics fixed,
// stereoRectify and the rectification maps.
#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "visnav/camera/calibration_io.hpp"
#include "visnav/camera/pinhole.hpp"

namespace visnav::camera {

struct BoardSpec {
  int cols = 9;           ///< inner corners per row
  int rows = 6;           ///< inner corners per column
  double square_m = 0.025;  ///< side of one square, metres
  /// The board's corners in its own plane (z = 0), row-major, as findChessboardCorners orders them.
  std::vector<cv::Point3f> object_points() const;
  void validate() const;
};

/// Parses "COLSxROWS" (e.g. "9x6"); throws visnav::Error otherwise.
BoardSpec parse_board(const std::string& text, double square_m);

struct CalibrationOptions {
  BoardSpec board;
  bool fix_aspect_ratio = false;    ///< CALIB_FIX_ASPECT_RATIO (fx / fy fixed at 1)
  bool zero_tangent = false;        ///< CALIB_ZERO_TANGENT_DIST
  bool fix_k3 = false;              ///< CALIB_FIX_K3
  int subpixel_window = 11;         ///< cornerSubPix half-window is (w, w) -> (2w+1)^2 pixels
  /// Outlier views: after a calibration, views whose RMS error exceeds
  /// max(outlier_factor * median view RMS, outlier_min_px) are dropped and the camera is
  /// recalibrated, at most max_rejection_rounds times, never below min_views views.
  double outlier_factor = 4.0;
  double outlier_min_px = 1.0;
  int max_rejection_rounds = 2;
  int min_views = 3;
};

struct ViewReport {
  std::string name;
  bool found = false;   ///< board detected
  bool used = false;    ///< used in the final calibration
  double rms_px = -1.0; ///< RMS reprojection error of this view (final model; -1 if not found)
};

struct CalibrationResult {
  CameraCalibration calibration;
  double rms_px = 0.0;  ///< RMS reprojection error over all used corners (calibrateCamera's)
  int views_used = 0;
  std::vector<ViewReport> views;
  /// Corners of every view (empty where not found), for stereo calibration.
  std::vector<std::vector<cv::Point2f>> corners;
};

/// Finds the inner corners of a chessboard with sub-pixel refinement; false if not found.
bool detect_chessboard(const cv::Mat& image, const BoardSpec& board,
                       std::vector<cv::Point2f>& corners, int subpixel_window = 11);

/// Loads images (any format cv::imread reads) as grey. Throws visnav::Error for missing or
/// unreadable files and for images of different sizes.
std::vector<cv::Mat> load_grey_images(const std::vector<std::string>& paths);

/// Calibrates one camera from chessboard views. Throws visnav::Error when the board is found in
/// fewer than options.min_views images (naming how many) or images differ in size.
CalibrationResult calibrate_camera(const std::vector<cv::Mat>& images,
                                   const std::vector<std::string>& names,
                                   const CalibrationOptions& options = {});

/// A rectified stereo rig: everything needed to rectify pairs and to triangulate.
struct StereoRectification {
  cv::Size size;
  cv::Mat R1, R2, P1, P2, Q;            ///< stereoRectify outputs (CV_64F)
  cv::Mat map1x, map1y, map2x, map2y;   ///< initUndistortRectifyMap (CV_16SC2 + CV_16UC1)
  Intrinsics rectified;                 ///< the rectified (shared) pinhole camera, from P1
  double baseline_m = 0.0;              ///< |T|; rectified cameras sit baseline_m apart along x
};

struct StereoCalibration {
  CameraCalibration left, right;
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();  ///< right_R_left (OpenCV's R)
  Eigen::Vector3d T = Eigen::Vector3d::Zero();      ///< right_t_left (OpenCV's T), metres
  double baseline_m() const { return T.norm(); }
};

struct StereoCalibrationResult {
  StereoCalibration rig;
  CalibrationResult left, right;  ///< the single-camera calibrations
  double rms_px = 0.0;            ///< stereoCalibrate's RMS over both images
  int pairs_used = 0;
};

/// Calibrates a rig from pairs of views of the same board (left[i] with right[i]); pairs where
/// either image lacks the board are skipped. Throws visnav::Error for mismatched lists or sizes.
StereoCalibrationResult calibrate_stereo(const std::vector<cv::Mat>& left,
                                         const std::vector<cv::Mat>& right,
                                         const std::vector<std::string>& names,
                                         const CalibrationOptions& options = {});

/// stereoRectify (zero disparity at infinity; alpha 0 keeps only valid pixels, 1 keeps all) and
/// the rectification maps.
StereoRectification rectify_stereo(const StereoCalibration& rig, double alpha = 0.0);

/// Remaps a pair into rectified images (outputs reallocated only on size change).
void rectify_pair(const StereoRectification& rect, const cv::Mat& left, const cv::Mat& right,
                  cv::Mat& left_out, cv::Mat& right_out);

/// OpenCV FileStorage (YAML or XML by extension) with image_width, image_height, M1, D1, M2, D2,
/// R, T, baseline_m and, for convenience, the rectification R1, R2, P1, P2, Q.
void write_stereo_calibration(const std::string& path, const StereoCalibration& rig,
                              const StereoRectification& rect);
/// Reads the fields write_stereo_calibration() writes (M1 D1 M2 D2 R T image_width
/// image_height are required); each missing or malformed field is a visnav::Error naming it.
StereoCalibration read_stereo_calibration(const std::string& path);

/// True if the file holds a stereo calibration (an "M1" or "T" field) rather than one camera.
bool is_stereo_calibration_file(const std::string& path);

}  // namespace visnav::camera
