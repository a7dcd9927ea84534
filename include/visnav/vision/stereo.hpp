#pragma once
// Dense disparity from a rectified stereo pair ("Stereo-Based Visual Navigation of Mobile Robots
// in Unknown Environments", section 3.1).
//
// The paper computes disparity with semi-global matching and mutual information (Hirschmueller's
// SGM-MI). We use OpenCV's StereoSGBM: the same semi-global path aggregation (here 3 or 8 paths)
// but with a Birchfield-Tomasi sampling-insensitive block cost on the image and its Sobel-x
// prefilter instead of a mutual-information pixel cost. MI is more robust to radiometric
// differences between the cameras; with the shared exposure of a rectified rig (and of our
// simulator) BT costs do as well and are much faster. On top: OpenCV's left-right consistency
// check (disp12MaxDiff), uniqueness test, speckle filter, and optionally the edge-aware
// weighted-least-squares post-filter of ximgproc (which uses an explicit right-matcher LR check).
#include <opencv2/core.hpp>
#include <string>

namespace visnav::vision {

/// Rectified stereo geometry for eq. (1): focal length f (pixels), baseline b (metres) and the
/// principal point (cu, cv).
struct StereoGeometry {
  double focal_px = 400.0;
  double baseline_m = 0.12;
  double cu = 319.5;
  double cv = 239.5;
  void validate() const;
  /// Z = f b / d.
  double depth(double disparity) const { return focal_px * baseline_m / disparity; }
  double disparity(double depth) const { return focal_px * baseline_m / depth; }
};

struct DisparityOptions {
  int max_disparity = 64;     ///< number of disparities searched (rounded up to a multiple of 16)
  int block_size = 5;         ///< odd, matched block side
  int p1 = 0;                 ///< SGM small-jump penalty; 0: 8 * channels * block^2
  int p2 = 0;                 ///< SGM large-jump penalty; 0: 32 * channels * block^2
  int uniqueness_ratio = 10;  ///< percent margin of the best cost over the second best
  int lr_max_diff = 1;        ///< left-right consistency tolerance (pixels); < 0 disables
  int speckle_window = 100;   ///< max speckle size (pixels) removed; 0 disables
  int speckle_range = 2;      ///< disparity variation within a connected component (pixels)
  int prefilter_cap = 31;
  /// Texture filter (as StereoBM's textureThreshold): pixels whose mean |Sobel x| over a
  /// texture_window square is below this are invalidated. SGM, like the paper's, happily matches
  /// sensor noise on a featureless sky and returns random disparities there; 0 disables.
  double min_texture = 3.5;
  int texture_window = 9;
  bool full_dp = false;       ///< 8-path SGM (slower); default: OpenCV's 3-way single-pass SGBM
  bool wls_filter = false;    ///< edge-aware WLS post-filter (ximgproc); fills holes
  double wls_lambda = 8000.0;
  double wls_sigma = 1.5;
  void validate() const;
};

struct DisparityResult {
  cv::Mat disparity;     ///< CV_32F left disparity in pixels; +inf where invalid
  double density = 0.0;  ///< fraction of valid pixels
};

/// Holds the matcher objects and buffers across frames (no per-frame allocation once sized).
class StereoMatcher {
 public:
  explicit StereoMatcher(const DisparityOptions& options = {});
  /// left / right: rectified, same size, grey or BGR 8-bit. Throws visnav::Error otherwise.
  const DisparityResult& compute(const cv::Mat& left, const cv::Mat& right);
  const DisparityOptions& options() const { return options_; }

 private:
  DisparityOptions options_;
  cv::Ptr<cv::Algorithm> left_, right_, wls_;
  cv::Mat grey_l_, grey_r_, raw_, raw_right_, filtered_, sobel_, texture_;
  DisparityResult result_;
};

/// One-shot convenience around StereoMatcher.
DisparityResult compute_disparity(const cv::Mat& left, const cv::Mat& right,
                                  const DisparityOptions& options = {});

/// Ground-truth disparity from the left optical depth (+inf stays +inf).
cv::Mat disparity_from_depth(const cv::Mat& depth, const StereoGeometry& geometry);

struct DisparityErrorStats {
  double density = 0.0;   ///< valid estimates / pixels with ground truth
  double bad1 = 0.0;      ///< fraction of valid estimates with |error| > 1 px
  double bad2 = 0.0;      ///< ... > 2 px
  double mean_abs_px = 0.0;
  double median_abs_px = 0.0;
  int evaluated = 0;      ///< pixels with ground truth (and outside the border)
};

/// Middlebury-style evaluation: only pixels where the ground truth is finite and positive and at
/// least `border` pixels away from the image edges (and the max-disparity band on the left) count.
DisparityErrorStats evaluate_disparity(const cv::Mat& disparity, const cv::Mat& truth,
                                       int left_border = 64, int border = 4);

/// Middlebury PFM (grey "Pf", little endian, bottom row first); +inf stays +inf.
void write_pfm(const std::string& path, const cv::Mat& disparity);
cv::Mat read_pfm(const std::string& path);

/// Turbo colour map of disparity / max_disparity; invalid pixels black.
cv::Mat colourise_disparity(const cv::Mat& disparity, double max_disparity);

}  // namespace visnav::vision
