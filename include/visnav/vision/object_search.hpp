#pragma once
// The searched object of "Stereo-Based Visual Navigation of Mobile Robots in Unknown
// Environments" (section 4.3): "presented to the mobile robot by only a sample image", found "by
// its corresponding hue histogram". Here: a hue-saturation (ours) or hue-only (the paper's)
// histogram of the sample's coloured pixels, back-projected (cv::calcBackProject) into the left image, the largest blob kept; the
// same in the right image of the rectified pair, which must lie on the same rows and to the left
// (positive disparity) — the stereo confirmation that rejects a red patch seen by one camera
// only; the disparity refined by matching the left blob's pixels along the right rows (masked
// normalised correlation, sub-pixel); and the object's 3-D position from that disparity, moved by the object's radius along
// the viewing ray (the cameras see the near surface of a ball, not its centre).
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "visnav/vision/stereo.hpp"

namespace visnav::vision {

/// What the object's histogram counts: hue and saturation (ours: a saturated red and a pale pink
/// differ) or hue alone (the paper's "hue histogram", section 4.3).
enum class ObjectHistogram { kHueSaturation, kHue };

struct ObjectModelOptions {
  ObjectHistogram histogram = ObjectHistogram::kHueSaturation;
  int hue_bins = 30;
  int saturation_bins = 32;
  int min_saturation = 60;  ///< pixels greyer than this carry no hue and are ignored
  int min_value = 40;       ///< nor are dark ones
  void validate() const;
};

struct ObjectModel {
  cv::Mat histogram;  ///< CV_32F, hue x saturation (or hue), normalised to a maximum of 255
  ObjectModelOptions options;
};

/// Learns the model from one sample image (BGR). A sample with fewer than 20 coloured pixels is
/// a visnav::Error (nothing to learn from).
ObjectModel learn_object(const cv::Mat& sample_bgr, const ObjectModelOptions& options = {});

struct ObjectDetectionOptions {
  double back_projection_threshold = 64;  ///< of 255
  double min_area_px = 30;
  double max_row_difference_px = 4;  ///< left/right centroids of a rectified pair
  /// Smaller / larger blob area of the pair below this: the object is partly hidden in one view
  /// (a nearer obstacle's edge), and its centroids and match would give a wrong disparity.
  double min_area_ratio = 0.85;
  double object_radius_m = 0.25;     ///< to place the centre behind the seen surface
  /// The blob's radius (sqrt(area / pi)) over the radius a ball of object_radius_m shows at the
  /// stereo range, at least this and at most its inverse: a small red patch on a nearer textured
  /// obstacle has the colour but not the size (0: no check). Measured on the clean exploration
  /// seeds 1-16 and 37: the ball 0.34-1.02 (0.34: partly hidden at 7 m), the red patch on a
  /// cylinder that seed 37 took for it at 1.9 m 0.07-0.10.
  double min_size_ratio = 0.3;
  void validate() const;
};

struct ObjectBlob {
  bool found = false;
  cv::Rect box;
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();  ///< pixels
  double area_px = 0.0;
  double probability = 0.0;  ///< mean of object_probability over the blob, 0-1 (Fig. 12-B)
};

/// The histogram back-projected into the image (CV_8U, 255 = the sample's most frequent colour;
/// 0 on grey and dark pixels, whose hue is noise): the paper's "probability of object" (Fig. 12-B).
cv::Mat object_probability(const cv::Mat& bgr, const ObjectModel& model);

/// The back-projection above threshold, after a 3x3 opening (CV_8U, 255 = object colour).
cv::Mat find_object_mask(const cv::Mat& bgr, const ObjectModel& model,
                         const ObjectDetectionOptions& options = {});
/// The largest blob of find_object_mask.
ObjectBlob find_object(const cv::Mat& bgr, const ObjectModel& model,
                       const ObjectDetectionOptions& options = {});

struct StereoObject {
  bool found = false;      ///< seen in both images, consistently
  const char* reason = "";  ///< why not: "not in left", "not in right", "rows differ", ...
  ObjectBlob left, right;
  double disparity_px = 0.0;
  Eigen::Vector3d position_camera = Eigen::Vector3d::Zero();  ///< centre, left optical frame
  /// The left blob's radius over the one expected at the stereo range (0: not measured).
  double size_ratio = 0.0;
  /// The left blob's centre from its apparent size alone (depth = focal * 2 radius / the box's
  /// larger side: an occluder's edge cuts one side, rarely both), whether or not the pair confirms
  /// it: the rough position of a ball seen by one camera (zero when not in left, or radius 0).
  Eigen::Vector3d left_position_camera = Eigen::Vector3d::Zero();
};

StereoObject locate_object(const cv::Mat& left_bgr, const cv::Mat& right_bgr,
                           const ObjectModel& model, const StereoGeometry& geometry,
                           const ObjectDetectionOptions& options = {});

}  // namespace visnav::vision
