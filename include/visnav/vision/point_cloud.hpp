#pragma once
// Disparity -> 3-D points in the left optical frame by eq. (1) of "Stereo-Based Visual Navigation
// of Mobile Robots in Unknown Environments": Z = f b / d, X = Z (x - cu) / f, Y = Z (y - cv) / f.
#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "visnav/vision/stereo.hpp"

namespace visnav::vision {

struct PointCloud {
  std::vector<Eigen::Vector3f> points;  ///< left optical frame (z forward, x right, y down), m
  std::vector<cv::Vec3b> colours;       ///< BGR, empty when no colour image was given
  void clear() {
    points.clear();
    colours.clear();
  }
  std::size_t size() const { return points.size(); }
};

struct PointCloudOptions {
  double min_depth_m = 0.2;  ///< nearer points are dropped
  double max_depth_m = 15.0; ///< farther points are dropped (depth error grows with Z^2)
  int stride = 1;            ///< use every stride-th pixel in x and y
  void validate() const;
};

/// Appends nothing: `cloud` is cleared and refilled (its capacity is reused across frames).
/// `colour` (optional, BGR 8-bit, same size) gives per-point colours.
void disparity_to_cloud(const cv::Mat& disparity, const StereoGeometry& geometry,
                        const PointCloudOptions& options, PointCloud& cloud,
                        const cv::Mat& colour = cv::Mat());

PointCloud disparity_to_cloud(const cv::Mat& disparity, const StereoGeometry& geometry,
                              const PointCloudOptions& options = {},
                              const cv::Mat& colour = cv::Mat());

/// ASCII PLY (x y z [red green blue]).
void write_ply(const std::string& path, const PointCloud& cloud);

}  // namespace visnav::vision
