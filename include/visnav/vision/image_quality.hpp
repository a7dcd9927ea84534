#pragma once
// Frames degraded as a whole: motion-blurred or swamped by sensor noise (the fault profile's
// blur and noise bursts, README.md "Faults"). Such a pair still yields corners, disparities and
// colour blobs, but wrong ones: with the standard profile, 7 px blurs alone placed the stereo
// exploration's ball 6.6 m off and drifted its odometry (docs/stereo-navigation.md, "Faults").
// The measure is the variance of the Laplacian (Pech-Pacheco et al. 2000) over the squared mean
// grey level (so an exposure change does not move it): a 7 px blur halves it on the rendered
// outdoor scene, a sigma-25 noise burst multiplies it by ~60, while it moves by a few per cent
// between frames of a turn. A frame is judged against the median of the last accepted ones.
// The first frame has nothing to be judged against, and a blurred first frame taken as the
// reference would refuse the sharp ones after it and seed the map from a blurred pair (seed 25
// of the stereo-mapping faults sweep: occupied IoU 0.18 instead of 0.33). So it is held back:
// the first frame that agrees with the one before it is the first accepted.
#include <deque>
#include <optional>
#include <opencv2/core.hpp>

namespace visnav::vision {

/// Variance of the Laplacian of the grey image over its squared mean (0 for a black image).
double laplacian_sharpness(const cv::Mat& image);

struct SharpnessGateOptions {
  int window = 5;          ///< the reference: median of this many last accepted frames
  double min_ratio = 0.6;  ///< below this fraction of the reference: blurred
  double max_ratio = 2.0;  ///< above this multiple: noisy
  /// After this many refusals in a row the scene itself has changed: the frame is accepted and
  /// the reference starts again from it.
  int max_refused = 3;
  void validate() const;
};

class SharpnessGate {
 public:
  explicit SharpnessGate(const SharpnessGateOptions& options = {});
  /// True if `image` is as sharp as the recent frames. Never for the first frame, nor while
  /// each frame disagrees with the one before it (settling()).
  bool accept(const cv::Mat& image);
  /// No frame has been accepted yet: the last one was refused for want of a reference.
  bool settling() const { return accepted_.empty(); }
  double last_sharpness() const { return last_; }
  /// What the last frame was judged against: the median of the last accepted frames, or while
  /// settling the frame before it (0 for the first frame).
  double reference() const { return reference_; }
  int refused() const { return refused_total_; }

 private:
  SharpnessGateOptions options_;
  std::deque<double> accepted_;
  double last_ = 0.0, reference_ = 0.0;
  std::optional<double> previous_;  ///< while settling: the frame before this one, if any
  int refused_in_row_ = 0, refused_total_ = 0;
};

}  // namespace visnav::vision
