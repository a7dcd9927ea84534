// The real planar pair with published truth (graf1 / graf3, H1to3p): which model each
// ModelSelection chooses, and our homography's error to the truth against findHomography
// (USAC_MAGSAC) on the same SIFT matches. Numbers in docs/two-view.md ("A real planar pair
// with published truth").
#include "graf_pair.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

namespace visnav::vision {
namespace {

const char* name(TwoViewModel m) { return m == TwoViewModel::kHomography ? "H" : "F"; }

TEST(GrafPair, ErrorMeasureSeesAPerturbedHomography) {
  // Control for the measure: the truth scores 0, the truth moved by 1 px in x scores 1 px.
  Eigen::Matrix3d H;
  H << 0.76, -0.30, 225.7, 0.33, 1.01, -77.0, 3.5e-4, -1.4e-5, 1;
  Eigen::Matrix3d shifted = H;
  shifted.row(0) += H.row(2);  // x' + 1 after dehomogenisation
  EXPECT_NEAR(test::h_error_to_truth(H, H, 800, 640, 800, 640), 0.0, 1e-12);
  EXPECT_NEAR(test::h_error_to_truth(shifted, H, 800, 640, 800, 640), 1.0, 1e-9);
}

TEST(GrafPair, HomographyAgainstPublishedTruthAndFindHomography) {
  const test::GrafEvaluation g = test::evaluate_graf(std::string(VISNAV_SOURCE_DIR) + "/data");
  ASSERT_EQ(g.status, "ok");
  const TwoViewResult& r = g.ours;
  std::printf(
      "graf1/graf3: %d matches; model GRIC inliers %s, GRIC all %s, parallax %s; F inliers %d, "
      "H inliers %d (ours), %d (OpenCV); GRIC inliers F %.1f H %.1f, all F %.1f H %.1f, sigma "
      "%.3f px; parallax points %d\n",
      g.matches, name(g.model[0]), name(g.model[1]), name(g.model[2]), r.fundamental.num_inliers,
      r.homography.num_inliers, g.opencv_inliers, r.gric_f, r.gric_h, r.gric_f_all, r.gric_h_all,
      r.gric_sigma_px, r.parallax_points);
  std::printf(
      "mean transfer error to H1to3p over the graf1 grid: ours %.3f px, findHomography "
      "USAC_MAGSAC %.3f px\n",
      g.ours_h_error_px, g.opencv_h_error_px);

  // Why F wins (docs/two-view.md): the matches' residuals to the true plane are anisotropic,
  // and a plane leaves F's epipole free to lay the epipolar lines along the larger error.
  const test::MatchedPair mp = test::match_pair(
      cv::imread(std::string(VISNAV_SOURCE_DIR) + "/data/graf1.png", cv::IMREAD_GRAYSCALE),
      cv::imread(std::string(VISNAV_SOURCE_DIR) + "/data/graf3.png", cv::IMREAD_GRAYSCALE), 0.8);
  ASSERT_EQ(static_cast<int>(mp.x1.size()), g.matches);
  const Eigen::Matrix3d Hti = g.truth.inverse();
  std::vector<double> ef, et;
  double along = 0, total = 0;
  for (std::size_t i = 0; i < mp.x1.size(); ++i) {
    if (!r.fundamental.inlier_mask[i]) continue;
    const Eigen::Vector2d d = mp.x2[i] - (g.truth * mp.x1[i].homogeneous()).hnormalized();
    if (d.norm() > 5) continue;  // off the true plane: a mismatch F happens to accept
    ef.push_back(sampson_error_sq(r.fundamental.model, mp.x1[i], mp.x2[i]));
    et.push_back(0.25 * symmetric_transfer_error_sq(g.truth, Hti, mp.x1[i], mp.x2[i]));
    const Eigen::Vector3d l = r.fundamental.model * mp.x1[i].homogeneous();
    along += std::pow(d.dot(Eigen::Vector2d(l.y(), -l.x()).normalized()), 2);
    total += d.squaredNorm();
  }
  ASSERT_GE(ef.size(), 200u);
  const auto median = [](std::vector<double> v) {
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
  };
  // Noise sigma implied by each model's residual medians (chi2(1) 0.455, chi2(2) 1.386).
  const double sigma_f = std::sqrt(median(ef) / 0.455), sigma_t = std::sqrt(median(et) / 1.386);
  std::printf(
      "%zu F inliers on the true plane: sigma implied by F %.3f px, by the true H %.3f "
      "px; share of the residual to the truth along F's epipolar lines %.3f (0.5 if "
      "isotropic)\n",
      ef.size(), sigma_f, sigma_t, along / total);

  EXPECT_GE(g.matches, 200);
  // Both homographies are within 2 px of the published truth, ours nearer than OpenCV's
  // (measured 1.780 vs 1.846 px with the Sampson refinement; 1.858 with the symmetric transfer
  // error it replaced, 0.6 % worse than OpenCV).
  EXPECT_LT(g.ours_h_error_px, 2.0);
  EXPECT_LT(g.opencv_h_error_px, 2.0);
  EXPECT_LT(g.ours_h_error_px, g.opencv_h_error_px);
  // The measured shortfall (the goal is H): GRIC on inliers (the default) and on all points say
  // F; the parallax criterion says F too, its 143 "parallax points" being the anisotropic
  // noise. If a change makes this H, update docs/two-view.md and flip these.
  EXPECT_EQ(g.model[0], TwoViewModel::kFundamental);
  EXPECT_EQ(g.model[1], TwoViewModel::kFundamental);
  EXPECT_EQ(g.model[2], TwoViewModel::kFundamental);
  // The diagnosis itself: F's residual implies two thirds of the true plane's noise, and most of
  // the residual lies along F's epipolar lines.
  EXPECT_LT(sigma_f, 0.8 * sigma_t);
  EXPECT_GT(along / total, 0.65);
}

}  // namespace
}  // namespace visnav::vision
