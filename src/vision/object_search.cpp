#include "visnav/vision/object_search.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "visnav/core/error.hpp"

namespace visnav::vision {

namespace {

cv::Mat hsv_of(const cv::Mat& bgr, const char* what) {
  require(!bgr.empty() && bgr.type() == CV_8UC3, "{}: expected a BGR 8-bit image, got {}", what,
          bgr.empty() ? std::string("an empty image") : cv::typeToString(bgr.type()));
  cv::Mat hsv;
  cv::cvtColor(bgr, hsv, cv::COLOR_BGR2HSV);
  return hsv;
}

cv::Mat coloured_mask(const cv::Mat& hsv, const ObjectModelOptions& o) {
  cv::Mat mask;
  cv::inRange(hsv, cv::Scalar(0, o.min_saturation, o.min_value), cv::Scalar(180, 256, 256), mask);
  return mask;
}

}  // namespace

void ObjectModelOptions::validate() const {
  require(hue_bins >= 2 && hue_bins <= 180 && saturation_bins >= 2 && saturation_bins <= 256,
          "object model: bins out of range ({} hue, {} saturation)", hue_bins, saturation_bins);
  require(min_saturation >= 0 && min_saturation < 256 && min_value >= 0 && min_value < 256,
          "object model: min saturation / value must be in [0, 255]");
}

void ObjectDetectionOptions::validate() const {
  require(std::isfinite(back_projection_threshold) && back_projection_threshold >= 0 &&
              back_projection_threshold < 255,
          "object detection: threshold must be in [0, 255)");
  require(std::isfinite(min_area_px) && min_area_px >= 1, "object detection: min area must be >= 1");
  require(std::isfinite(max_row_difference_px) && max_row_difference_px >= 0,
          "object detection: max row difference must be >= 0");
  require(std::isfinite(object_radius_m) && object_radius_m >= 0,
          "object detection: radius must be >= 0");
  require(std::isfinite(min_area_ratio) && min_area_ratio >= 0 && min_area_ratio <= 1,
          "object detection: min area ratio must be in [0, 1]");
  require(std::isfinite(min_size_ratio) && min_size_ratio >= 0 && min_size_ratio <= 1,
          "object detection: min size ratio must be in [0, 1]");
}

namespace {

// calcHist / calcBackProject arguments of a model: channels 0 (hue) [and 1 (saturation)].
struct HistogramLayout {
  int channels[2] = {0, 1};
  int sizes[2];
  float hue[2] = {0, 180}, sat[2] = {0, 256};
  const float* ranges[2] = {hue, sat};
  int dims;
  explicit HistogramLayout(const ObjectModelOptions& o)
      : sizes{o.hue_bins, o.saturation_bins},
        dims(o.histogram == ObjectHistogram::kHue ? 1 : 2) {}
};

}  // namespace

ObjectModel learn_object(const cv::Mat& sample_bgr, const ObjectModelOptions& options) {
  options.validate();
  const cv::Mat hsv = hsv_of(sample_bgr, "object sample");
  const cv::Mat mask = coloured_mask(hsv, options);
  require(cv::countNonZero(mask) >= 20,
          "object sample: only {} coloured pixels (saturation >= {}, value >= {}): nothing to learn",
          cv::countNonZero(mask), options.min_saturation, options.min_value);
  ObjectModel m;
  m.options = options;
  HistogramLayout h(options);
  cv::calcHist(&hsv, 1, h.channels, mask, m.histogram, h.dims, h.sizes, h.ranges);
  cv::normalize(m.histogram, m.histogram, 0, 255, cv::NORM_MINMAX);
  return m;
}

cv::Mat object_probability(const cv::Mat& bgr, const ObjectModel& model) {
  require(!model.histogram.empty(), "object detection: the model is empty");
  const cv::Mat hsv = hsv_of(bgr, "object detection");
  HistogramLayout h(model.options);
  cv::Mat back;
  cv::calcBackProject(&hsv, 1, h.channels, model.histogram, back, h.ranges);
  back &= coloured_mask(hsv, model.options);  // grey pixels' hue is noise
  return back;
}

namespace {

cv::Mat threshold_probability(const cv::Mat& back, const ObjectDetectionOptions& options) {
  cv::Mat binary = back > options.back_projection_threshold;
  cv::morphologyEx(binary, binary, cv::MORPH_OPEN, cv::Mat::ones(3, 3, CV_8U));
  return binary;
}

}  // namespace

cv::Mat find_object_mask(const cv::Mat& bgr, const ObjectModel& model,
                         const ObjectDetectionOptions& options) {
  options.validate();
  return threshold_probability(object_probability(bgr, model), options);
}

namespace {

ObjectBlob largest_blob(const cv::Mat& binary, const cv::Mat& probability,
                        const ObjectDetectionOptions& options) {
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(binary, labels, stats, centroids, 8, CV_32S);
  ObjectBlob blob;
  int best = 0;
  for (int k = 1; k < n; ++k) {
    const double area = stats.at<int>(k, cv::CC_STAT_AREA);
    if (area < options.min_area_px || area <= blob.area_px) continue;
    blob.found = true;
    blob.area_px = area;
    blob.box = {stats.at<int>(k, cv::CC_STAT_LEFT), stats.at<int>(k, cv::CC_STAT_TOP),
                stats.at<int>(k, cv::CC_STAT_WIDTH), stats.at<int>(k, cv::CC_STAT_HEIGHT)};
    blob.centroid = {centroids.at<double>(k, 0), centroids.at<double>(k, 1)};
    best = k;
  }
  if (blob.found) blob.probability = cv::mean(probability, labels == best)[0] / 255.0;
  return blob;
}

// The largest blob of an image and (optionally) its thresholded mask.
ObjectBlob find_blob(const cv::Mat& bgr, const ObjectModel& model,
                     const ObjectDetectionOptions& options, cv::Mat* mask = nullptr) {
  options.validate();
  const cv::Mat probability = object_probability(bgr, model);
  cv::Mat binary = threshold_probability(probability, options);
  ObjectBlob blob = largest_blob(binary, probability, options);
  if (mask) *mask = binary;
  return blob;
}

}  // namespace

ObjectBlob find_object(const cv::Mat& bgr, const ObjectModel& model,
                       const ObjectDetectionOptions& options) {
  return find_blob(bgr, model, options);
}

StereoObject locate_object(const cv::Mat& left_bgr, const cv::Mat& right_bgr,
                           const ObjectModel& model, const StereoGeometry& geometry,
                           const ObjectDetectionOptions& options) {
  geometry.validate();
  require(left_bgr.size() == right_bgr.size(), "object detection: left {}x{} and right {}x{} differ",
          left_bgr.cols, left_bgr.rows, right_bgr.cols, right_bgr.rows);
  StereoObject out;
  cv::Mat left_mask;  // also the match mask
  out.left = find_blob(left_bgr, model, options, &left_mask);
  if (!out.left.found) {
    out.reason = "not in left";
    return out;
  }
  const double size_px = std::max(out.left.box.width, out.left.box.height);
  if (options.object_radius_m > 0 && size_px > 0) {
    const double z = geometry.focal_px * 2.0 * options.object_radius_m / size_px;
    const Eigen::Vector3d ray((out.left.centroid.x() - geometry.cu) / geometry.focal_px,
                              (out.left.centroid.y() - geometry.cv) / geometry.focal_px, 1.0);
    out.left_position_camera = z * ray;  // the centre: z is the ball's, not its surface's
  }
  out.right = find_object(right_bgr, model, options);
  if (!out.right.found) {
    out.reason = "not in right";
    return out;
  }
  if (std::abs(out.left.centroid.y() - out.right.centroid.y()) > options.max_row_difference_px) {
    out.reason = "rows differ";
    return out;
  }
  if (std::min(out.left.area_px, out.right.area_px) <
      options.min_area_ratio * std::max(out.left.area_px, out.right.area_px)) {
    out.reason = "partly hidden in one view";
    return out;
  }
  // A blob cut by the image border has a shifted centroid, hence a wrong disparity: wait until
  // the whole object is in view.
  const cv::Rect inside(1, 1, left_bgr.cols - 2, left_bgr.rows - 2);
  if ((out.left.box & inside) != out.left.box || (out.right.box & inside) != out.right.box) {
    out.reason = "at the image border";
    return out;
  }
  // The blobs' centroids differ by the shape of their thresholded masks; the disparity comes
  // from matching the left blob's pixels (its mask, so the background around the ball does not
  // vote) along the same rows of the right image, around the centroids' disparity.
  const double rough = out.left.centroid.x() - out.right.centroid.x();
  const cv::Rect tb = out.left.box;
  const int search = std::max(4, tb.width / 2);
  const int x0 = std::max(0, tb.x - static_cast<int>(std::lround(rough)) - search);
  const int x1 = std::min(right_bgr.cols, tb.x + tb.width - static_cast<int>(std::lround(rough)) + search);
  out.disparity_px = rough;
  if (x1 - x0 > tb.width + 2) {
    const cv::Mat mask = left_mask(tb).clone();
    cv::Mat scores;
    cv::matchTemplate(right_bgr(cv::Rect(x0, tb.y, x1 - x0, tb.height)), left_bgr(tb), scores,
                      cv::TM_CCORR_NORMED, mask);
    cv::Point best;
    cv::minMaxLoc(scores, nullptr, nullptr, nullptr, &best);
    double sub = 0.0;  // parabola through the best score and its neighbours
    if (best.x > 0 && best.x + 1 < scores.cols) {
      const float a = scores.at<float>(0, best.x - 1), b = scores.at<float>(0, best.x),
                  c = scores.at<float>(0, best.x + 1);
      const double denom = a - 2.0 * b + c;
      if (std::abs(denom) > 1e-12) sub = std::clamp(0.5 * (a - c) / denom, -0.5, 0.5);
    }
    out.disparity_px = tb.x - (x0 + best.x + sub);
  }
  const double z = geometry.depth(out.disparity_px);
  const Eigen::Vector3d surface((out.left.centroid.x() - geometry.cu) * z / geometry.focal_px,
                                (out.left.centroid.y() - geometry.cv) * z / geometry.focal_px, z);
  out.position_camera = surface + options.object_radius_m * surface.normalized();
  const double expected_px = geometry.focal_px * options.object_radius_m / out.position_camera.z();
  out.size_ratio = expected_px > 0.0 && std::isfinite(expected_px)
                       ? std::sqrt(out.left.area_px / M_PI) / expected_px
                       : 0.0;
  if (options.min_size_ratio > 0.0 && !(out.size_ratio >= options.min_size_ratio &&
                                        out.size_ratio <= 1.0 / options.min_size_ratio)) {
    out.reason = "size disagrees with its range";
    return out;
  }
  out.found = true;
  return out;
}

}  // namespace visnav::vision
