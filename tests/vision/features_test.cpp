#include "visnav/vision/features.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "visnav/core/error.hpp"
#include "visnav/vision/matching.hpp"
#include "visnav/vision/robust.hpp"

namespace visnav::vision {
namespace {

const std::string kData = std::string(VISNAV_SOURCE_DIR) + "/data/";

TEST(Matching, MutualBestAndRatio) {
  cv::Mat a = (cv::Mat_<float>(3, 2) << 0, 0, 10, 10, 5, 5);
  cv::Mat b = (cv::Mat_<float>(2, 2) << 0.1f, 0, 9, 9);
  const auto m = match_descriptors(a, b);
  ASSERT_EQ(m.size(), 2u);  // row 2 (5,5) is nobody's mutual best
  EXPECT_EQ(m[0].index1, 0);
  EXPECT_EQ(m[0].index2, 0);
  EXPECT_NEAR(m[0].distance, 0.01f, 1e-5);  // squared L2
  EXPECT_EQ(m[1].index1, 1);
  EXPECT_EQ(m[1].index2, 1);
  MatchOptions strict;
  strict.ratio = 0.1;
  EXPECT_EQ(match_descriptors(a, b, strict).size(), 1u);
  EXPECT_TRUE(match_descriptors(cv::Mat(), b).empty());
  EXPECT_THROW(match_descriptors(a, cv::Mat(2, 3, CV_32F, cv::Scalar(0))), visnav::Error);
}

TEST(Bucketing, CapsPerCell) {
  std::vector<cv::KeyPoint> k;
  for (int i = 0; i < 50; ++i) k.emplace_back(cv::Point2f(1.f + i * 0.1f, 1.f), 3.f, -1, i);
  k.emplace_back(cv::Point2f(90.f, 90.f), 3.f, -1, 0.5f);
  bucket_keypoints(k, cv::Size(100, 100), 2, 2, 5);
  EXPECT_EQ(k.size(), 6u);
  EXPECT_FLOAT_EQ(k[0].response, 49.f);  // strongest kept first
}

TEST(Features, BoxPairGivesPlausibleHomography) {
  const cv::Mat a = cv::imread(kData + "box.png", cv::IMREAD_GRAYSCALE);
  const cv::Mat b = cv::imread(kData + "box_in_scene.png", cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(a.empty() || b.empty());
  for (FeatureType type : {FeatureType::kSift, FeatureType::kHarrisLaplace, FeatureType::kOrb}) {
    FeatureOptions fo;
    fo.type = type;
    FeatureExtractor ex(fo);
    const Features fa = ex.extract(a);
    const Features fb = ex.extract(b);
    const auto m = match_descriptors(fa.descriptors, fb.descriptors);
    std::vector<Eigen::Vector2d> x1, x2;
    for (const auto& mm : m)
      x1.emplace_back(fa.keypoints[mm.index1].pt.x, fa.keypoints[mm.index1].pt.y),
          x2.emplace_back(fb.keypoints[mm.index2].pt.x, fb.keypoints[mm.index2].pt.y);
    RobustOptions ro;
    ro.sigma_px = 1.5;
    const auto h = estimate_homography(x1, x2, ro);
    ASSERT_TRUE(h.ok) << to_string(type) << ": " << h.status;
    EXPECT_GE(h.num_inliers, type == FeatureType::kSift ? 40 : 15) << to_string(type);
    // The box (324x223) appears smaller in the scene: the box centre maps inside the scene
    // image and the area scale is well below 1.
    const Eigen::Vector3d c = h.model * Eigen::Vector3d(162, 111, 1);
    EXPECT_GT(c.x() / c.z(), 0);
    EXPECT_LT(c.x() / c.z(), b.cols);
    EXPECT_GT(c.y() / c.z(), 0);
    EXPECT_LT(c.y() / c.z(), b.rows);
    const Eigen::Matrix3d Hn = h.model / h.model(2, 2);
    const double det = Hn.topLeftCorner<2, 2>().determinant();
    EXPECT_GT(det, 0.1) << to_string(type);
    EXPECT_LT(det, 0.9) << to_string(type);
  }
}

TEST(Features, CopyOfPreviousResultSurvivesNextExtract) {
  // Two same-size images with the same keypoint cap: the descriptor buffer has the same shape,
  // and a reused buffer would overwrite the copy held by the caller.
  const cv::Mat a = cv::imread(kData + "box_in_scene.png", cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(a.empty());
  cv::Mat b;
  cv::flip(a, b, 1);
  for (FeatureType type : {FeatureType::kSift, FeatureType::kOrb}) {
    FeatureOptions fo;
    fo.type = type;
    fo.max_features = 200;
    FeatureExtractor ex(fo);
    const Features fa = ex.extract(a);
    const cv::Mat before = fa.descriptors.clone();
    const Features fb = ex.extract(b);
    ASSERT_EQ(fa.descriptors.rows, fb.descriptors.rows) << to_string(type);
    EXPECT_EQ(cv::norm(fa.descriptors, before, cv::NORM_INF), 0.0) << to_string(type);
    EXPECT_GT(cv::norm(fa.descriptors, fb.descriptors, cv::NORM_INF), 0.0) << to_string(type);
  }
}

TEST(Features, TextureLessAndBadImages) {
  FeatureExtractor ex;
  const cv::Mat flat(240, 320, CV_8UC1, cv::Scalar(128));
  EXPECT_TRUE(ex.extract(flat).keypoints.empty());
  EXPECT_THROW(ex.extract(cv::Mat()), visnav::Error);
  EXPECT_THROW(ex.extract(cv::Mat(10, 10, CV_32F)), visnav::Error);
  EXPECT_THROW(parse_feature_type("surf"), visnav::Error);
}

}  // namespace
}  // namespace visnav::vision
