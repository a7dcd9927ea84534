#pragma once
// OpenCV's graffiti pair (graf1 / graf3 of the Oxford affine-covariant dataset, Mikolajczyk et
// al.: a planar wall seen with a large change of viewpoint) with its published homography
// H1to3p (x3 ~ H13 x1). Runs our SIFT matching and estimate_two_view and, on the same matches,
// cv::findHomography (USAC_MAGSAC); both homographies are scored against the published truth.
// Used by tests/vision/graf_pair_test.cpp and `visnav bench` (section two_view_pairs).
#include <Eigen/Geometry>
#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>

#include "match_quality.hpp"
#include "visnav/vision/two_view.hpp"

namespace visnav::test {

/// Mean of |H x - H_truth x| over a grid (step `step` px) of image-1 points whose true transfer
/// lands inside image 2 (w2 x h2): the error of H as a map, independent of either estimator's
/// inliers. +inf when H sends a grid point to infinity.
inline double h_error_to_truth(const Eigen::Matrix3d& H, const Eigen::Matrix3d& H_truth, int w1,
                               int h1, int w2, int h2, double step = 10.0) {
  double sum = 0;
  int n = 0;
  for (double y = 0; y < h1; y += step)
    for (double x = 0; x < w1; x += step) {
      const Eigen::Vector3d p(x, y, 1);
      const Eigen::Vector3d t = H_truth * p;
      const Eigen::Vector2d q = t.hnormalized();
      if (!(t.z() > 0) || q.x() < 0 || q.y() < 0 || q.x() >= w2 || q.y() >= h2) continue;
      const Eigen::Vector3d e = H * p;
      if (std::abs(e.z()) < 1e-12) return INFINITY;
      sum += (e.hnormalized() - q).norm();
      ++n;
    }
  return n > 0 ? sum / n : INFINITY;
}

struct GrafEvaluation {
  std::string status;  ///< "ok", or which file could not be read
  int matches = 0;
  MatchedPair matched;  ///< our SIFT matches (ratio 0.8), as given to both estimators
  /// estimate_two_view's model by ModelSelection (kGricInliers, kGricAll, kParallax).
  vision::TwoViewModel model[3]{};
  vision::TwoViewResult ours;  ///< the default selection's full result
  Eigen::Matrix3d truth = Eigen::Matrix3d::Identity(), opencv = Eigen::Matrix3d::Zero();
  int opencv_inliers = 0;
  double ours_h_error_px = INFINITY;    ///< h_error_to_truth of ours.homography.model
  double opencv_h_error_px = INFINITY;  ///< same for findHomography (USAC_MAGSAC, 3 px)
  int width1 = 0, height1 = 0, width2 = 0, height2 = 0;
};

/// `data_dir` holds graf1.png, graf3.png and H1to3p.xml (the project's data/).
inline GrafEvaluation evaluate_graf(const std::string& data_dir) {
  GrafEvaluation g;
  const cv::Mat a = cv::imread(data_dir + "/graf1.png", cv::IMREAD_GRAYSCALE);
  const cv::Mat b = cv::imread(data_dir + "/graf3.png", cv::IMREAD_GRAYSCALE);
  cv::FileStorage fs;
  cv::Mat H13;
  if (a.empty() || b.empty()) {
    g.status = "cannot read " + data_dir + "/graf1.png or graf3.png";
    return g;
  }
  if (!fs.open(data_dir + "/H1to3p.xml", cv::FileStorage::READ) ||
      (fs["H13"] >> H13, H13.rows != 3 || H13.cols != 3)) {
    g.status = "cannot read H13 from " + data_dir + "/H1to3p.xml";
    return g;
  }
  cv::cv2eigen(H13, g.truth);
  g.width1 = a.cols, g.height1 = a.rows, g.width2 = b.cols, g.height2 = b.rows;
  g.matched = match_pair(a, b, 0.8);
  const MatchedPair& mp = g.matched;
  g.matches = static_cast<int>(mp.x1.size());
  vision::TwoViewOptions tv;
  for (int k = 2; k >= 0; --k) {  // ends with the default (kGricInliers, k = 0)
    tv.selection = static_cast<vision::ModelSelection>(k);
    g.ours = vision::estimate_two_view(mp.x1, mp.x2, tv, mp.scores);
    if (!g.ours.ok) {
      g.status = "estimate_two_view: " + g.ours.status;
      return g;
    }
    g.model[k] = g.ours.model;
  }
  g.ours_h_error_px =
      h_error_to_truth(g.ours.homography.model, g.truth, a.cols, a.rows, b.cols, b.rows);
  cv::Mat mask;
  const cv::Mat Hcv = cv::findHomography(mp.c1, mp.c2, cv::USAC_MAGSAC, 3.0, mask, 10000, 0.999);
  if (Hcv.rows == 3 && Hcv.cols == 3) {
    cv::cv2eigen(Hcv, g.opencv);
    g.opencv_inliers = cv::countNonZero(mask);
    g.opencv_h_error_px = h_error_to_truth(g.opencv, g.truth, a.cols, a.rows, b.cols, b.rows);
  }
  g.status = "ok";
  return g;
}

/// A graf match counted correct: within this distance of H1to3p's transfer of its graf1 point.
inline constexpr double kGrafCorrectPx = 2.0;

/// Our matches of `g` (evaluate_graf's) against OpenCV SIFT + cross-check of the same images,
/// each scored by its transfer error to the published homography (no epipole: the scene is a
/// plane).
inline MatchComparison graf_match_comparison(const std::string& data_dir, const GrafEvaluation& g) {
  const cv::Mat a = cv::imread(data_dir + "/graf1.png", cv::IMREAD_GRAYSCALE);
  const cv::Mat b = cv::imread(data_dir + "/graf3.png", cv::IMREAD_GRAYSCALE);
  const auto error = [&](const Eigen::Vector2d& x1, const Eigen::Vector2d& x2) {
    const Eigen::Vector3d t = g.truth * x1.homogeneous();
    return t.z() > 0 ? (t.hnormalized() - x2).norm() : INFINITY;
  };
  MatchComparison m;
  m.ours = score_matches(g.matched, error, kGrafCorrectPx);
  m.opencv = score_matches(opencv_sift_crosscheck(a, b), error, kGrafCorrectPx);
  return m;
}

}  // namespace visnav::test
