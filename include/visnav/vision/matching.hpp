#pragma once
// Brute-force descriptor matching: squared L2 for float descriptors, Hamming for binary ones,
// mutual-best in both directions ("Nonholonomic epipolar visual servoing" section III-A) and an
// optional Lowe ratio test. Every match keeps its distance, which orders robust sampling.
#include <opencv2/core.hpp>
#include <vector>

namespace visnav::vision {

struct Match {
  int index1 = -1;       ///< row in the first descriptor set
  int index2 = -1;       ///< row in the second
  float distance = 0.f;  ///< squared L2 or Hamming; lower is better
};

struct MatchOptions {
  bool mutual = true;   ///< keep i <-> j only if each is the other's best
  double ratio = 0.0;   ///< > 0: best / second-best distance (L2, not squared) below this
  double max_distance = 0.0;  ///< > 0: reject matches with a larger distance
};

/// Matches the rows of d1 against d2 (same type and width; CV_32F or CV_8U). Reuses `work`
/// (the distance matrix) across calls when given. Empty input gives no matches.
std::vector<Match> match_descriptors(const cv::Mat& d1, const cv::Mat& d2,
                                     const MatchOptions& options = {}, cv::Mat* work = nullptr);

}  // namespace visnav::vision
