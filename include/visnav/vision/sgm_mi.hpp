#pragma once
// Semi-global matching with a mutual-information pixel cost, written as H. Hirschmueller,
// "Stereo Processing by Semiglobal Matching and Mutual Information", IEEE PAMI 30(2), 2008
// describes it: the disparity method of "Stereo-Based Visual Navigation of Mobile Robots in
// Unknown Environments", section 3.1 (our default is OpenCV's StereoSGBM, see stereo.hpp).
//
// - Pixelwise cost (section 3.1.2, eqs. 5-10 area): the joint histogram of the intensities of
//   corresponding pixels (the right image warped by the current disparity; pixels without a
//   disparity, the left-right check's occlusions and mismatches, left out), Parzen-smoothed with a
//   Gaussian, its log smoothed again: h12 = -log(P12 * g) * g; the entropies of each image
//   likewise from the marginals; mi(i, k) = h1(i) + h2(k) - h12(i, k); C(p, d) = -mi(I1(p), I2(q)).
// - Hierarchical computation (section 3.1.3): a random disparity at 1/coarsest_scale of the
//   size, coarsest_iterations runs of the whole matcher there, then one run per level up (factor
//   2 each) with the MI table computed from the disparity of the level below.
// - Aggregation over 8 paths (eqs. 11-14), P2 adapted to the intensity gradient along the path:
//   a forward sweep over the rows (4 paths) and a backward one (4 paths and the selection), the
//   disparity axis in 8-lane int16 vectors (OpenCV's universal intrinsics: SSE2, NEON).
// - Disparity selection (eq. 14), quadratic sub-pixel fit, the right disparity from the same
//   aggregated cost (section 3.3), a 3x3 median on both and the left-right check.
// Output convention of DisparityResult: CV_32F left disparity in pixels, +inf where invalid.
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

namespace visnav::vision {

/// The pixel cost of SgmMatcher. kAbsoluteDifference (|I1 - I2| in grey levels times
/// ad_scale, no hierarchy) is the control that shows what the MI cost buys.
enum class SgmCost { kMutualInformation, kAbsoluteDifference };

struct SgmOptions {
  int max_disparity = 64;  ///< disparities 0 .. max_disparity - 1 searched (>= 2)
  SgmCost cost = SgmCost::kMutualInformation;
  /// MI in nats times this becomes the integer cost. The paper scales by 1024 into 11 bits; with
  /// P1 and P2' below that makes the smoothness 16x weaker (Middlebury bad 1 px 25 / 21 % instead
  /// of 7.4 / 4.1 %: docs/stereo-navigation.md, "SGM with mutual information"), and the
  /// penalties cannot grow 16x within 16-bit sums.
  double mi_scale = 64.0;
  double ad_scale = 16.0;  ///< kAbsoluteDifference: cost per grey level
  /// Costs are clamped to this so that 8 paths of L <= C + P2 sum into 16 bits.
  int max_cost = 4095;
  int p1 = 300;   ///< small-jump penalty (cost units)
  int p2 = 3000;  ///< P2': large-jump penalty divided by |I_p - I_{p-r}| (never below P1)
  double parzen_sigma = 1.0;  ///< Gaussian of the Parzen window and the log's smoothing (bins)
  int coarsest_scale = 16;    ///< power of 2: the size divisor of the first level
  int coarsest_iterations = 3;
  double lr_tolerance_px = 1.0;  ///< |d_left - d_right| accepted by the left-right check
  std::uint64_t seed = 1;        ///< the random initial disparity
  /// Aggregation paths: 8 (the paper's; two sweeps over the rows, the cost volume kept between
  /// them), or one sweep as OpenCV's SGBM: 5 (left, top left, top, top right, right) or 4 (not
  /// the right).
  int paths = 8;
  /// Peak filtering (section 3.4.1): connected segments (4-neighbours whose disparities differ by
  /// at most 1 px) of fewer than this many pixels are invalidated, the paper's 20; 0: off.
  int peak_filter_px = 20;
  void validate() const;
};

/// Holds the cost and aggregation buffers across frames (sized on the first call).
class SgmMatcher {
 public:
  explicit SgmMatcher(const SgmOptions& options = {});
  /// left / right: rectified 8-bit grey images of the same size, wider than max_disparity.
  /// Returns the left disparity (CV_32F, +inf invalid); throws visnav::Error on bad input.
  const cv::Mat& compute(const cv::Mat& left, const cv::Mat& right);
  const SgmOptions& options() const { return options_; }
  /// The cost table C(i, k) (256 x 256 CV_16U) of the last full-resolution level.
  const cv::Mat& cost_table() const { return table_; }

 private:
  // One SGM run on a level: costs from table_, the paths' aggregation, selection, LR check.
  void match(const cv::Mat& left, const cv::Mat& right, int disparities, cv::Mat& disparity);
  void mi_table(const cv::Mat& left, const cv::Mat& right, const cv::Mat& disparity);
  void ad_table();
  /// Section 3.4.1 on the final map (buffers kept across calls).
  void peak_filter(int max_size, cv::Mat& disparity);
  SgmOptions options_;
  cv::Mat table_, right_disp_, result_, fixed_, speckle_buffer_;
  std::vector<std::int16_t> cost_, sum_, path_, mins_, aux_;
};

}  // namespace visnav::vision
