// Geometric homography refinement (LM on the Sampson error) against the DLT alone,
// with exact truth on synthetic plane points, and against cv::findHomography (USAC_MAGSAC) on
// the box / box_in_scene SIFT matches (no published truth: symmetric transfer RMS on the points
// both call inliers, and the Sampson RMS the refinement minimises). Table in docs/two-view.md.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>

#include "visnav/core/rng.hpp"
#include "matched_pair.hpp"
#include "visnav/vision/homography.hpp"
#include "visnav/vision/robust.hpp"
#include "visnav/vision/two_view.hpp"

namespace visnav::vision {
namespace {

double transfer_rms(const Eigen::Matrix3d& H, std::span<const Eigen::Vector2d> a,
                    std::span<const Eigen::Vector2d> b) {
  const Eigen::Matrix3d Hi = H.inverse();
  double s = 0;
  for (std::size_t i = 0; i < a.size(); ++i) s += symmetric_transfer_error_sq(H, Hi, a[i], b[i]);
  return std::sqrt(s / (2.0 * static_cast<double>(a.size())));
}

double sampson_rms(const Eigen::Matrix3d& H, std::span<const Eigen::Vector2d> a,
                   std::span<const Eigen::Vector2d> b) {
  double s = 0;
  for (std::size_t i = 0; i < a.size(); ++i) s += homography_sampson_error_sq(H, a[i], b[i]);
  return std::sqrt(s / static_cast<double>(a.size()));
}

// The Sampson error against its closed forms: 0 on the homography; with H = I and x2 = x1 + d,
// the nearest consistent pair moves each point by d / 2, so the error is |d|^2 / 2 exactly; with
// H a scaling by s about the origin and x2 = s x1 + d, it is |d|^2 / (1 + s^2) (the Jacobian's
// weights: a wrong derivative changes these).
TEST(HomographyRefine, SampsonErrorMatchesItsClosedForms) {
  const Eigen::Vector2d x1(120.0, -45.0), d(0.6, -0.8);
  EXPECT_NEAR(homography_sampson_error_sq(Eigen::Matrix3d::Identity(), x1, x1), 0.0, 1e-18);
  EXPECT_NEAR(homography_sampson_error_sq(Eigen::Matrix3d::Identity(), x1, x1 + d),
              0.5 * d.squaredNorm(), 1e-12);
  const double s = 1.7;
  const Eigen::Matrix3d S = Eigen::Vector3d(s, s, 1.0).asDiagonal();
  EXPECT_NEAR(homography_sampson_error_sq(S, x1, s * x1 + d), d.squaredNorm() / (1 + s * s),
              1e-12);
  // The scale of H does not matter.
  EXPECT_NEAR(homography_sampson_error_sq(3.0 * S, x1, s * x1 + d),
              homography_sampson_error_sq(S, x1, s * x1 + d), 1e-12);
}

TEST(HomographyRefine, LmBeatsDltAgainstTheTruth) {
  // A strongly projective H, noise 1 px in both images (the DLT's algebraic error is biased).
  Eigen::Matrix3d Ht;
  Ht << 0.8, 0.25, 40, -0.15, 0.9, 30, 6e-4, 4e-4, 1;
  Rng rng(3);
  double dlt_err = 0, lm_err = 0;
  for (int trial = 0; trial < 10; ++trial) {
    std::vector<Eigen::Vector2d> a, b, a_true;
    for (int i = 0; i < 60; ++i) {
      const Eigen::Vector2d p(rng.uniform(0, 640), rng.uniform(0, 480));
      const Eigen::Vector2d q = (Ht * p.homogeneous()).hnormalized();
      a_true.push_back(p);
      a.push_back(p + Eigen::Vector2d(rng.normal(0, 1), rng.normal(0, 1)));
      b.push_back(q + Eigen::Vector2d(rng.normal(0, 1), rng.normal(0, 1)));
    }
    const Eigen::Matrix3d H0 = *homography_dlt(a, b);
    const Eigen::Matrix3d H1 = refine_homography_sampson(H0, a, b);
    EXPECT_LE(sampson_rms(H1, a, b), sampson_rms(H0, a, b) + 1e-9);  // what LM minimises
    // Error to the truth: mean transfer distance of the true points through H vs Ht.
    for (const auto& p : a_true) {
      const Eigen::Vector2d t = (Ht * p.homogeneous()).hnormalized();
      dlt_err += ((H0 * p.homogeneous()).hnormalized() - t).norm();
      lm_err += ((H1 * p.homogeneous()).hnormalized() - t).norm();
    }
  }
  std::printf("synthetic: mean transfer error to the truth DLT %.3f px, LM %.3f px\n",
              dlt_err / 600, lm_err / 600);
  EXPECT_LT(lm_err, dlt_err);
}

TEST(HomographyRefine, BoxPairAgainstFindHomography) {
  const std::string dir = std::string(VISNAV_SOURCE_DIR) + "/data/";
  const cv::Mat a = cv::imread(dir + "box.png", cv::IMREAD_GRAYSCALE);
  const cv::Mat b = cv::imread(dir + "box_in_scene.png", cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(a.empty());
  ASSERT_FALSE(b.empty());
  const test::MatchedPair mp = test::match_pair(a, b, 0.8);
  const auto& [x1, x2, c1, c2, scores] = mp;
  ASSERT_GE(x1.size(), 30u);
  const RobustResult ours = estimate_homography(x1, x2);
  ASSERT_TRUE(ours.ok) << ours.status;
  cv::Mat mask;
  const cv::Mat Hcv = cv::findHomography(c1, c2, cv::USAC_MAGSAC, 3.0, mask, 10000, 0.999);
  ASSERT_FALSE(Hcv.empty());
  Eigen::Matrix3d Ho;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) Ho(i, j) = Hcv.at<double>(i, j);
  std::vector<Eigen::Vector2d> a_in, b_in;
  for (std::size_t i = 0; i < x1.size(); ++i)
    if (ours.inlier_mask[i] && mask.at<std::uint8_t>(static_cast<int>(i))) {
      a_in.push_back(x1[i]);
      b_in.push_back(x2[i]);
    }
  ASSERT_GE(a_in.size(), 20u);
  const Eigen::Matrix3d dlt = *homography_dlt(a_in, b_in);
  const Eigen::Matrix3d lm = refine_homography_sampson(dlt, a_in, b_in);
  std::printf("box: %zu matches, %zu common inliers (ours %d, OpenCV %d); symmetric transfer / "
              "Sampson RMS on them: DLT %.4f / %.4f px, DLT+LM %.4f / %.4f px, ours (MSAC model) "
              "%.4f / %.4f px, findHomography USAC_MAGSAC %.4f / %.4f px\n",
              x1.size(), a_in.size(), ours.num_inliers, cv::countNonZero(mask),
              transfer_rms(dlt, a_in, b_in), sampson_rms(dlt, a_in, b_in),
              transfer_rms(lm, a_in, b_in), sampson_rms(lm, a_in, b_in),
              transfer_rms(ours.model, a_in, b_in), sampson_rms(ours.model, a_in, b_in),
              transfer_rms(Ho, a_in, b_in), sampson_rms(Ho, a_in, b_in));
  // LM minimises exactly the Sampson cost on these points: no other H does better on it.
  EXPECT_LE(sampson_rms(lm, a_in, b_in), sampson_rms(dlt, a_in, b_in) + 1e-9);
  EXPECT_LE(sampson_rms(lm, a_in, b_in), sampson_rms(Ho, a_in, b_in) + 1e-6);
  // And the symmetric transfer error stays OpenCV's to a thousandth of a pixel.
  EXPECT_LT(std::abs(transfer_rms(lm, a_in, b_in) - transfer_rms(Ho, a_in, b_in)), 1e-3);
}

}  // namespace
}  // namespace visnav::vision
