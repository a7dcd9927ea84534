#pragma once
// Two-view geometry between two images, end to end: features, mutual matching, robust F and H,
// GRIC and epipoles ("Nonholonomic epipolar visual servoing", section III). The one code path
// behind `visnav epipolar` and the Python binding visnav.two_view().
#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "visnav/vision/features.hpp"
#include "visnav/vision/matching.hpp"
#include "visnav/vision/two_view.hpp"

namespace visnav::vision {

struct ImagePairOptions {
  std::string features = "sift";     ///< sift | harris-laplace | orb
  std::string estimator = "mapsac";  ///< mapsac | msac | ransac | opencv (USAC_MAGSAC for F)
  int max_features = 2000;
};

struct ImagePairResult {
  Features features1, features2;
  std::vector<Match> matches;          ///< mutual matches, image 1 -> image 2
  std::vector<Eigen::Vector2d> x1, x2;  ///< matched pixels, one per match
  TwoViewResult geometry;              ///< geometry.ok is always true (failures throw)
  double detect_ms = 0.0, match_ms = 0.0, estimate_ms = 0.0;
  bool homography_model() const { return geometry.model == TwoViewModel::kHomography; }
};

/// Reads an image as 8-bit BGR; throws visnav::Error naming a missing or unreadable file.
cv::Mat read_colour_image(const std::string& path);

/// Features, matches and two-view geometry of img1 (current) and img2 (reference), 8-bit grey or
/// BGR. Throws visnav::Error for unknown options, too few features or matches, or when no model
/// can be estimated.
ImagePairResult analyse_image_pair(const cv::Mat& img1, const cv::Mat& img2,
                                   const ImagePairOptions& options = {});

/// The summary `visnav epipolar --json` prints: matches, inliers, model, F, H (row-major, null
/// if none), epipoles (null at infinity), GRIC, timings, options and status.
nlohmann::json image_pair_json(const ImagePairResult& result, const ImagePairOptions& options);

}  // namespace visnav::vision
