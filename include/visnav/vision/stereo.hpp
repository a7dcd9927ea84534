#pragma once
// Dense disparity from a rectified stereo pair ("Stereo-Based Visual Navigation of Mobile Robots
// in Unknown Environments", section 3.1).
//
// The paper computes disparity with semi-global matching and mutual information (Hirschmueller's
// SGM-MI). By default we use OpenCV's StereoSGBM: the same semi-global path aggregation (here 3
// or 8 paths) but with a Birchfield-Tomasi sampling-insensitive block cost on the image and its
// Sobel-x prefilter instead of a mutual-information pixel cost. The paper's matcher is built too
// (sgm_mi.hpp, `cost = DisparityCost::kMutualInformation`, scenario key
// `perception.disparity_cost: mi`): our own 8-path SGM with the hierarchical MI cost. MI is more
// robust to radiometric differences between the cameras (measured on Middlebury with a tone curve
// on the right image: docs/stereo-navigation.md, "SGM with mutual information"); with the shared
// exposure of a rectified rig (and of our simulator: bad 2 px 2.1-2.8 % for both on the rendered
// pairs) SGBM does about as well at a fifth of the CPU time. On top of SGBM: OpenCV's left-right
// consistency check (disp12MaxDiff), uniqueness test, speckle filter, and optionally the edge-aware
// weighted-least-squares post-filter of ximgproc (which uses an explicit right-matcher LR check).
//
// `dense` adds the post-processing of Hirschmueller (2008), section 3.4, on the SGBM (or SGM-MI)
// output: a
// right disparity map for the left-right check (by default taken from the left map, a z-buffer in
// which each right pixel keeps the nearest left pixel mapped onto it; `right_from_left = false`
// computes it by a second SGBM pass on the swapped pair, as the paper does, at about twice the
// time), which also tells occlusions (no right pixel maps back onto the left one) from mismatches; occluded pixels filled from the background
// side (second-lowest of the nearest valid disparities along 8 directions) and mismatches from
// their neighbourhood (median of the same 8); a 3x3 median; and a per-pixel confidence.
// Untextured pixels (the texture filter) carry no information and are never filled.
#include <memory>
#include <opencv2/core.hpp>
#include <string>

#include "visnav/vision/sgm_mi.hpp"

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

/// How a disparity gets its fraction of a pixel. OpenCV's SGBM fits a parabola to the
/// aggregated SGM cost, which is not parabolic (the P1 penalty makes it V-shaped near the
/// minimum) and pulls values towards whole pixels. The others re-fit on the images: the block's
/// sum of squared differences at the whole disparity and its two neighbours with a parabola
/// (exact for SSD of a locally linear image), or its sum of absolute differences with
/// equiangular lines (Shimizu and Okutomi, "Precise sub-pixel estimation on area-based
/// matching", ICCV 2001, eq. (9): the fit that matches SAD's V-shaped cost).
enum class Subpixel { kSgbm, kParabolaSsd, kEquiangularSad };

/// The matcher: OpenCV's StereoSGBM (its Birchfield-Tomasi block cost, ours) or our SGM with the
/// hierarchical mutual-information pixel cost (sgm_mi.hpp, the paper's).
enum class DisparityCost { kSgbm, kMutualInformation };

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
  bool full_dp = false;     ///< 8-path SGM (slower); default: OpenCV's 3-way single-pass SGBM
  Subpixel subpixel = Subpixel::kSgbm;  ///< not with dense or wls_filter
  int subpixel_window = 5;              ///< odd side of the re-fit's block
  bool wls_filter = false;  ///< edge-aware WLS post-filter (ximgproc); fills holes
  double wls_lambda = 8000.0;
  double wls_sigma = 1.5;
  bool dense = false;            ///< Hirschmueller post-processing (see above); excludes wls_filter
  double lr_tolerance_px = 1.0;  ///< dense: |d_left - d_right| accepted as consistent
  int fill_radius = 64;          ///< dense: how far (pixels) the 8 fill directions look
  int min_fill_directions = 3;   ///< dense: directions that must find a valid pixel to fill
  /// dense: the right view's disparity for the left-right check taken from the left map itself
  /// (each right pixel keeps the nearest left pixel mapped onto it, a z-buffer: the uniqueness
  /// constraint) instead of a second SGBM pass on the swapped pair (about half the time).
  bool right_from_left = true;
  /// kMutualInformation: SgmMatcher with the options below (its max_disparity is the one above,
  /// rounded up as for SGBM) replaces SGBM; the texture filter, the sub-pixel re-fit and dense
  /// (with right_from_left) still apply, p1, p2, block_size, uniqueness, speckle and lr_max_diff
  /// do not (SGM-MI has its own penalties and left-right check); not with wls_filter.
  DisparityCost cost = DisparityCost::kSgbm;
  SgmOptions mi;
  void validate() const;
};

struct DisparityResult {
  cv::Mat disparity;  ///< CV_32F left disparity in pixels; +inf where invalid
  /// CV_32F in [0, 1]: how far the disparity can be trusted (dense mode; otherwise 1 where valid,
  /// 0 elsewhere). Consistent matches score 0.5..1 (LR agreement, texture, smoothness), filled
  /// pixels below 0.4 (agreement of their fill candidates), invalid ones 0.
  cv::Mat confidence;
  double density = 0.0;  ///< fraction of valid pixels
  int occluded = 0;      ///< dense: pixels classified as occluded (before filling)
  int mismatched = 0;    ///< dense: pixels classified as mismatched (before filling)
  int filled = 0;        ///< dense: occluded + mismatched pixels that got a value
};

/// Holds the matcher objects and buffers across frames (no per-frame allocation once sized).
class StereoMatcher {
 public:
  explicit StereoMatcher(const DisparityOptions& options = {});
  /// left / right: rectified, same size, grey or BGR 8-bit. Throws visnav::Error otherwise.
  const DisparityResult& compute(const cv::Mat& left, const cv::Mat& right);
  const DisparityOptions& options() const { return options_; }

 private:
  cv::Ptr<cv::Algorithm> left_, right_, wls_;
  std::unique_ptr<SgmMatcher> sgm_;  // cost == kMutualInformation
  // Dense mode: fills the holes of the left-right check and scores every disparity, in four
  // steps (see stereo.cpp).
  void densify();
  void check_left_right();
  void sweep_candidates();
  void fill_holes();
  void smooth_and_score();
  DisparityOptions options_;
  cv::Mat grey_l_, grey_r_, raw_, raw_right_, filtered_, sobel_, texture_, texture_right_,
      right_disp_, label_;
  std::vector<cv::Mat> candidates_;  // dense: nearest valid disparity per fill direction
  DisparityResult result_;
};

/// One-shot convenience around StereoMatcher.
DisparityResult compute_disparity(const cv::Mat& left, const cv::Mat& right,
                                  const DisparityOptions& options = {});

/// Ground-truth disparity from the left optical depth (+inf stays +inf).
cv::Mat disparity_from_depth(const cv::Mat& depth, const StereoGeometry& geometry);

struct DisparityErrorStats {
  double density = 0.0;  ///< valid estimates / pixels with ground truth
  double bad1 = 0.0;     ///< fraction of valid estimates with |error| > 1 px
  double bad2 = 0.0;     ///< ... > 2 px
  double mean_abs_px = 0.0;
  double median_abs_px = 0.0;
  /// Fraction of all evaluated pixels that are invalid or off by > 2 px (Middlebury's
  /// "invalid = bad" figure: a hole is as useless to a planner as a wrong value).
  double bad2_all = 0.0;
  double bad1_all = 0.0;  ///< the same for 1 px
  int evaluated = 0;  ///< pixels with ground truth (and outside the border)
};

/// Middlebury-style evaluation: only pixels where the ground truth is finite and positive and at
/// least `border` pixels away from the image edges (and the max-disparity band on the left) count.
DisparityErrorStats evaluate_disparity(const cv::Mat& disparity, const cv::Mat& truth,
                                       int left_border = 64, int border = 4);

/// How well `confidence` ranks errors: the area under the ROC curve of telling good pixels
/// (|error| <= bad_px) from bad ones by confidence, over the valid estimates that have ground
/// truth (same borders as evaluate_disparity). 0.5 = chance, 1 = every good pixel ranks above
/// every bad one. Returns 0.5 when there are no good or no bad pixels.
double confidence_auc(const cv::Mat& disparity, const cv::Mat& confidence, const cv::Mat& truth,
                      double bad_px = 2.0, int left_border = 64, int border = 4);

/// Middlebury PFM (grey "Pf", little endian, bottom row first); +inf stays +inf.
void write_pfm(const std::string& path, const cv::Mat& disparity);
cv::Mat read_pfm(const std::string& path);

/// Turbo colour map of disparity / max_disparity; invalid pixels black.
cv::Mat colourise_disparity(const cv::Mat& disparity, double max_disparity);

}  // namespace visnav::vision
