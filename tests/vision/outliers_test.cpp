// Injected outlier matches: the stated fraction of the second points is replaced by other
// matches' (so every one is wrong and inside the image), the rest untouched, deterministically
// from the seed; parallel arrays (a stereo match's left and right pixels) are swapped together.
#include "visnav/vision/outliers.hpp"

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "visnav/core/error.hpp"

using namespace visnav;

namespace {

std::vector<Eigen::Vector2d> grid_points(int n) {
  std::vector<Eigen::Vector2d> p;
  for (int i = 0; i < n; ++i) p.emplace_back(i % 10 * 30.0, i / 10 * 20.0);
  return p;
}

}  // namespace

TEST(MatchOutliers, ReplaceTheStatedFractionByOtherMatchesPoints) {
  for (const int n : {10, 37, 200}) {
    const std::vector<Eigen::Vector2d> clean = grid_points(n);
    std::vector<Eigen::Vector2d> pts = clean;
    const std::vector<std::size_t> wrong = vision::make_match_outliers(0.3, 7).apply(pts);
    EXPECT_EQ(wrong.size(), static_cast<std::size_t>(std::lround(0.3 * n))) << n;
    std::size_t changed = 0;
    for (int i = 0; i < n; ++i) {
      const auto k = static_cast<std::size_t>(i);
      const bool is_wrong = std::find(wrong.begin(), wrong.end(), k) != wrong.end();
      changed += pts[k] != clean[k];
      if (!is_wrong) {
        EXPECT_EQ(pts[k], clean[k]) << i;
      } else {
        // A wrong match takes another match's point (the grid's points are distinct).
        EXPECT_NE(pts[k], clean[k]) << i;
        EXPECT_NE(std::find(clean.begin(), clean.end(), pts[k]), clean.end()) << i;
      }
    }
    EXPECT_EQ(changed, wrong.size());
  }
}

TEST(MatchOutliers, DeterministicFromTheSeed) {
  auto corrupted = [](std::uint64_t seed) {
    std::vector<Eigen::Vector2d> pts = grid_points(100);
    const vision::MatchOutliers o = vision::make_match_outliers(0.3, seed);
    o.apply(pts);
    o.apply(pts);  // a copy shares the stream: the second frame draws anew
    return pts;
  };
  EXPECT_EQ(corrupted(3), corrupted(3));
  EXPECT_NE(corrupted(3), corrupted(4));
}

TEST(MatchOutliers, ParallelArraysSwapTogether) {
  std::vector<cv::Point2f> left, right;
  for (int i = 0; i < 50; ++i) {
    left.emplace_back(static_cast<float>(i), 1.0f);
    right.emplace_back(static_cast<float>(i) - 0.5f, 1.0f);  // each pair: disparity 0.5
  }
  const auto wrong = vision::make_match_outliers(0.3, 1).apply(left, right);
  EXPECT_EQ(wrong.size(), 15u);
  for (std::size_t i = 0; i < left.size(); ++i) EXPECT_FLOAT_EQ(left[i].x - right[i].x, 0.5f);
}

TEST(MatchOutliers, OffChangesNothingAndTheFractionIsChecked) {
  std::vector<Eigen::Vector2d> pts = grid_points(20);
  const auto clean = pts;
  EXPECT_TRUE(vision::MatchOutliers{}.apply(pts).empty());
  EXPECT_TRUE(vision::make_match_outliers(0.0, 1).apply(pts).empty());
  std::vector<Eigen::Vector2d> one = {{1, 2}};
  EXPECT_TRUE(vision::make_match_outliers(0.5, 1).apply(one).empty());  // no other match
  EXPECT_EQ(pts, clean);
  EXPECT_THROW(vision::make_match_outliers(1.5, 1), Error);
  EXPECT_THROW(vision::make_match_outliers(-0.1, 1), Error);
}
