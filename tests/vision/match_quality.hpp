#pragma once
// Issue 26's reference for our features and matching: plain OpenCV SIFT (cv::SIFT::create() with
// its default settings) and brute-force L2 matching with cross-check, of the same images; the
// share of matches consistent with the true geometry, and the epipole of OpenCV's own estimator
// (USAC_MAGSAC) fed with either match set. Used by `visnav bench` (section two_view_pairs).
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/features2d.hpp>
#include <optional>

#include "matched_pair.hpp"

namespace visnav::test {

/// OpenCV's SIFT with default settings, BFMatcher(NORM_L2, crossCheck = true).
inline MatchedPair opencv_sift_crosscheck(const cv::Mat& img1, const cv::Mat& img2) {
  const cv::Ptr<cv::SIFT> sift = cv::SIFT::create();
  std::vector<cv::KeyPoint> k1, k2;
  cv::Mat d1, d2;
  sift->detectAndCompute(img1, cv::noArray(), k1, d1);
  sift->detectAndCompute(img2, cv::noArray(), k2, d2);
  std::vector<cv::DMatch> matches;
  if (!d1.empty() && !d2.empty()) cv::BFMatcher(cv::NORM_L2, true).match(d1, d2, matches);
  MatchedPair p;
  for (const cv::DMatch& m : matches) {
    p.c1.push_back(k1[m.queryIdx].pt);
    p.c2.push_back(k2[m.trainIdx].pt);
    p.x1.emplace_back(p.c1.back().x, p.c1.back().y);
    p.x2.emplace_back(p.c2.back().x, p.c2.back().y);
    p.scores.push_back(m.distance);
  }
  return p;
}

/// How many matches have `error(x1, x2)` (pixels) below `threshold_px`.
template <class Error>
int count_correct(const MatchedPair& mp, Error error, double threshold_px) {
  int n = 0;
  for (std::size_t i = 0; i < mp.x1.size(); ++i) n += error(mp.x1[i], mp.x2[i]) < threshold_px;
  return n;
}

/// cv::findFundamentalMat(USAC_MAGSAC, 1 px, 0.999, 10000 iterations) on the matches; nullopt
/// when it returns no single 3x3 model.
inline std::optional<Eigen::Matrix3d> magsac_fundamental(const MatchedPair& mp) {
  if (mp.c1.size() < 8) return std::nullopt;
  cv::Mat mask;
  const cv::Mat F = cv::findFundamentalMat(mp.c1, mp.c2, cv::USAC_MAGSAC, 1.0, 0.999, 10000, mask);
  if (F.rows != 3 || F.cols != 3) return std::nullopt;
  Eigen::Matrix3d Fe;
  cv::cv2eigen(F, Fe);
  return Fe;
}

/// USAC_MAGSAC's result depends on the order of its input (its sampler draws indices from a
/// fixed seed), and on a weakly determined pair one order's epipole can be several times off
/// another's (the strong-rotation pair, matched from all SIFT features: 6.4 px as the median of
/// 11 orders, 1.3 px of 41; docs/two-view.md): the median of `error(F)` over `orders` orders of the
/// matches (the given one, then shuffles from a fixed seed), +inf where MAGSAC fails.
template <class Error>
double median_magsac_error(const MatchedPair& mp, Error error, int orders = 41) {
  std::vector<double> errors;
  std::vector<int> order(mp.c1.size());
  std::iota(order.begin(), order.end(), 0);
  cv::RNG rng(12345);
  MatchedPair shuffled;
  for (int k = 0; k < orders; ++k) {
    shuffled.c1.clear(), shuffled.c2.clear();
    for (int i : order) shuffled.c1.push_back(mp.c1[i]), shuffled.c2.push_back(mp.c2[i]);
    const std::optional<Eigen::Matrix3d> F = magsac_fundamental(shuffled);
    errors.push_back(F ? error(*F) : INFINITY);
    cv::randShuffle(order, 1.0, &rng);
  }
  std::nth_element(errors.begin(), errors.begin() + orders / 2, errors.end());
  return errors[orders / 2];
}

/// One match set scored against the truth.
struct MatchSetQuality {
  int matches = 0;
  int correct = 0;                 ///< consistent with the true geometry
  double correct_share = NAN;      ///< correct / matches
  double magsac_epipole_px = NAN;  ///< median_magsac_error of the epipole; +inf at infinity
};

/// Ours against OpenCV SIFT + cross-check on the same images.
struct MatchComparison {
  MatchSetQuality ours, opencv;
};

template <class Error>
MatchSetQuality score_matches(const MatchedPair& mp, Error error, double threshold_px) {
  MatchSetQuality q;
  q.matches = static_cast<int>(mp.x1.size());
  q.correct = count_correct(mp, error, threshold_px);
  if (q.matches > 0) q.correct_share = static_cast<double>(q.correct) / q.matches;
  return q;
}

}  // namespace visnav::test
