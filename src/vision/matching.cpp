#include "visnav/vision/matching.hpp"

#include <cmath>
#include <limits>

#include "visnav/core/error.hpp"

namespace visnav::vision {

std::vector<Match> match_descriptors(const cv::Mat& d1, const cv::Mat& d2,
                                     const MatchOptions& options, cv::Mat* work) {
  std::vector<Match> out;
  if (d1.empty() || d2.empty()) return out;
  require(d1.type() == d2.type() && d1.cols == d2.cols,
          "matching: descriptor sets differ in type or width");
  require(d1.type() == CV_32F || d1.type() == CV_8U, "matching: descriptors must be CV_32F or CV_8U");
  cv::Mat local;
  cv::Mat& D = work ? *work : local;
  if (d1.type() == CV_32F) {
    // |a - b|^2 = |a|^2 + |b|^2 - 2 a.b: one GEMM instead of n1 n2 loops.
    cv::gemm(d1, d2, -2.0, cv::noArray(), 0.0, D, cv::GEMM_2_T);
    cv::Mat n1, n2;
    cv::reduce(d1.mul(d1), n1, 1, cv::REDUCE_SUM);
    cv::reduce(d2.mul(d2), n2, 1, cv::REDUCE_SUM);
    for (int i = 0; i < D.rows; ++i) {
      float* row = D.ptr<float>(i);
      const float a = n1.at<float>(i);
      for (int j = 0; j < D.cols; ++j) row[j] = std::max(0.f, row[j] + a + n2.at<float>(j));
    }
  } else {
    cv::Mat di;  // Hamming distances must be computed into CV_32S
    cv::batchDistance(d1, d2, di, CV_32S, cv::noArray(), cv::NORM_HAMMING);
    di.convertTo(D, CV_32F);
  }
  const bool squared = d1.type() == CV_32F;
  std::vector<int> best_of_col(D.cols, -1);
  if (options.mutual) {
    std::vector<float> col_min(D.cols, std::numeric_limits<float>::infinity());
    for (int i = 0; i < D.rows; ++i) {
      const float* row = D.ptr<float>(i);
      for (int j = 0; j < D.cols; ++j)
        if (row[j] < col_min[j]) col_min[j] = row[j], best_of_col[j] = i;
    }
  }
  for (int i = 0; i < D.rows; ++i) {
    const float* row = D.ptr<float>(i);
    int best = -1;
    float b1 = std::numeric_limits<float>::infinity(), b2 = b1;
    for (int j = 0; j < D.cols; ++j) {
      if (row[j] < b1) {
        b2 = b1, b1 = row[j], best = j;
      } else if (row[j] < b2) {
        b2 = row[j];
      }
    }
    if (best < 0) continue;
    if (options.mutual && best_of_col[best] != i) continue;
    if (options.ratio > 0 && std::isfinite(b2)) {
      const double r = squared ? std::sqrt(b1 / std::max(b2, 1e-30f)) : b1 / std::max(b2, 1e-30f);
      if (r >= options.ratio) continue;
    }
    if (options.max_distance > 0 && b1 > options.max_distance) continue;
    out.push_back({i, best, b1});
  }
  return out;
}

}  // namespace visnav::vision
