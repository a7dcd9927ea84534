#pragma once
// SIFT matches of an image pair as point lists (Eigen and OpenCV), for the tests that compare
// our two-view estimation with OpenCV's on the same matches.
#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <vector>

#include "visnav/vision/features.hpp"
#include "visnav/vision/matching.hpp"

namespace visnav::test {

struct MatchedPair {
  std::vector<Eigen::Vector2d> x1, x2;
  std::vector<cv::Point2f> c1, c2;
  std::vector<float> scores;  ///< descriptor distances (lower = better)
};

/// SIFT (up to `max_features`), mutual matching with the given ratio test.
inline MatchedPair match_pair(const cv::Mat& img1, const cv::Mat& img2, double ratio,
                              int max_features = 1500) {
  vision::FeatureOptions fo;
  fo.max_features = max_features;
  vision::FeatureExtractor ex1(fo), ex2(fo);
  const vision::Features& f1 = ex1.extract(img1);
  const vision::Features& f2 = ex2.extract(img2);
  vision::MatchOptions mo;
  mo.ratio = ratio;
  MatchedPair p;
  for (const auto& m : vision::match_descriptors(f1.descriptors, f2.descriptors, mo)) {
    p.c1.push_back(f1.keypoints[m.index1].pt);
    p.c2.push_back(f2.keypoints[m.index2].pt);
    p.x1.emplace_back(p.c1.back().x, p.c1.back().y);
    p.x2.emplace_back(p.c2.back().x, p.c2.back().y);
    p.scores.push_back(m.distance);
  }
  return p;
}

}  // namespace visnav::test
