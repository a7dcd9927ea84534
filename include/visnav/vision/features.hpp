#pragma once
// Keypoints and descriptors: SIFT (OpenCV), Harris-Laplace with SIFT descriptors (ours, see
// harris_laplace.hpp) and ORB, as used by "Nonholonomic epipolar visual servoing" section III-A.
#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>
#include <string>
#include <vector>

#include "visnav/vision/harris_laplace.hpp"

namespace visnav::vision {

enum class FeatureType { kSift, kHarrisLaplace, kOrb };

/// Parses "sift", "harris-laplace" or "orb"; throws visnav::Error otherwise.
FeatureType parse_feature_type(const std::string& name);
const char* to_string(FeatureType type);

struct FeatureOptions {
  FeatureType type = FeatureType::kSift;
  int max_features = 1000;  ///< strongest kept (0 = all)
  /// Bucketing: a grid of cells, at most `max_per_cell` strongest per cell (0 = off), so that
  /// features cover the image and the epipolar geometry is well conditioned.
  int grid_cols = 0;
  int grid_rows = 0;
  int max_per_cell = 0;
  HarrisLaplaceOptions harris_laplace;
  double sift_contrast_threshold = 0.04;  ///< OpenCV's default
};

struct Features {
  std::vector<cv::KeyPoint> keypoints;
  cv::Mat descriptors;  ///< CV_32F (SIFT) or CV_8U (ORB), one row per keypoint
  bool binary = false;  ///< Hamming distances when true
};

/// Keeps at most `max_per_cell` strongest keypoints (by response) per grid cell.
void bucket_keypoints(std::vector<cv::KeyPoint>& keypoints, cv::Size image_size, int cols, int rows,
                      int max_per_cell);

/// Detector state reused across frames (the OpenCV detectors and image buffers), for the
/// per-frame servo loop. Not thread-safe; one per thread.
class FeatureExtractor {
 public:
  explicit FeatureExtractor(const FeatureOptions& options = {});
  /// Detects and describes. Accepts 8-bit grey or BGR; throws visnav::Error on empty input.
  /// The returned reference is overwritten by the next call; a copy of it stays valid (the
  /// descriptor buffer is reused only while nobody else holds it).
  const Features& extract(const cv::Mat& image);
  const FeatureOptions& options() const { return options_; }

 private:
  FeatureOptions options_;
  cv::Ptr<cv::SIFT> sift_;
  cv::Ptr<cv::ORB> orb_;
  cv::Mat gray_;
  Features out_;
};

/// One-shot convenience wrapper around FeatureExtractor.
Features extract_features(const cv::Mat& image, const FeatureOptions& options = {});

}  // namespace visnav::vision
