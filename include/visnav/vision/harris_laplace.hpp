#pragma once
// Harris-Laplace interest points (Mikolajczyk & Schmid, "Scale & affine invariant interest
// point detectors", IJCV 2004), the detector of "Nonholonomic epipolar visual servoing" [15]:
// multi-scale Harris corners, each kept at the scale where the scale-normalised Laplacian
// |sigma^2 (Lxx + Lyy)| peaks. Debian's OpenCV lacks xfeatures2d, so this is ours.
#include <opencv2/core.hpp>
#include <vector>

namespace visnav::vision {

struct HarrisLaplaceOptions {
  double sigma0 = 1.5;        ///< first integration scale (pixels)
  double scale_step = 1.4;    ///< xi: sigma_n = sigma0 xi^n
  int num_scales = 8;
  double diff_ratio = 0.7;    ///< differentiation scale = diff_ratio * integration scale
  double alpha = 0.06;        ///< Harris det - alpha trace^2
  double harris_threshold = 1e-6;  ///< on the scale-normalised cornerness (images in [0, 1])
  double laplacian_threshold = 0.02;
  /// Size written into cv::KeyPoint (diameter = size_factor * sigma), sets the SIFT patch.
  double size_factor = 2.0;
};

/// Keypoints with position, size (scale), response (cornerness) and dominant orientation
/// (gradient histogram, as SIFT) so that OpenCV's SIFT descriptor can describe them.
std::vector<cv::KeyPoint> detect_harris_laplace(const cv::Mat& gray,
                                                const HarrisLaplaceOptions& options = {});

/// Sets `kp.octave` to the level of OpenCV's SIFT Gaussian pyramid (sigma 1.6, `octave_layers`
/// per octave, no upsampled octave) whose blur is closest to the descriptor scale size / 2, in
/// SIFT's packing (octave | layer << 8). SIFT's `compute` samples the descriptor from that level
/// image, so each keypoint is described at its own scale, not from the finest image.
void set_sift_octave(cv::KeyPoint& kp, int octave_layers = 3);

}  // namespace visnav::vision
