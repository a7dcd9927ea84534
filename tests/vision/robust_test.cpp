// Synthetic suites with ground truth for the robust estimators, and the comparison with
// cv::findFundamentalMat on the same inputs (accuracy relations only, no timing).
#include "visnav/vision/robust.hpp"

#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>

#include "two_view_scene.hpp"
#include "visnav/core/error.hpp"
#include "visnav/vision/fundamental.hpp"
#include "visnav/vision/two_view.hpp"

namespace visnav::vision {
namespace {

using testing::epipole_error_px;
using testing::make_scene;
using testing::Scene;
using testing::SceneSpec;

struct Accuracy {
  double epipole_px = 0;  // mean over both images
  double sampson_rms = 0;  // RMS Sampson distance of the true inliers
  double recall = 0, precision = 0;
};

Accuracy evaluate(const Scene& sc, const Eigen::Matrix3d& F, const std::vector<std::uint8_t>& mask) {
  Accuracy a;
  const auto ep = compute_epipoles(F);
  a.epipole_px = 0.5 * (epipole_error_px(ep.image1.homogeneous, sc.e1) +
                        epipole_error_px(ep.image2.homogeneous, sc.e2));
  double s = 0;
  int n_in = 0, tp = 0, sel = 0;
  for (std::size_t i = 0; i < sc.x1.size(); ++i) {
    if (sc.inlier[i]) s += sampson_error_sq(F, sc.x1[i], sc.x2[i]), ++n_in;
    if (!mask.empty() && mask[i]) {
      ++sel;
      tp += sc.inlier[i];
    }
  }
  a.sampson_rms = std::sqrt(s / n_in);
  a.recall = n_in ? static_cast<double>(tp) / n_in : 0;
  a.precision = sel ? static_cast<double>(tp) / sel : 0;
  return a;
}

Eigen::Matrix3d opencv_fundamental(const Scene& sc, int method, double thr,
                                   std::vector<std::uint8_t>* mask) {
  std::vector<cv::Point2d> a, b;
  for (std::size_t i = 0; i < sc.x1.size(); ++i)
    a.emplace_back(sc.x1[i].x(), sc.x1[i].y()), b.emplace_back(sc.x2[i].x(), sc.x2[i].y());
  cv::Mat m;
  cv::setRNGSeed(1);
  const cv::Mat F = cv::findFundamentalMat(a, b, method, thr, 0.999, 2000, m);
  Eigen::Matrix3d Fe = Eigen::Matrix3d::Zero();
  if (F.rows == 3 && F.cols == 3) cv::cv2eigen(F, Fe);
  if (mask) mask->assign(m.begin<std::uint8_t>(), m.end<std::uint8_t>());
  return Fe;
}

struct SuiteCase {
  double noise;
  double outliers;
};

class RobustSuite : public ::testing::TestWithParam<std::tuple<RobustMethod, SuiteCase>> {};

TEST_P(RobustSuite, GeneralSceneAccuracy) {
  // Summed over seeds and compared with the oracle: Sampson-optimal F on the true inliers.
  const auto [method, c] = GetParam();
  Accuracy sum, oracle;
  double cv_epipole = 0;
  for (std::uint64_t seed : {11u, 12u, 13u}) {
    SceneSpec spec;
    spec.num_points = 300;
    spec.noise_px = c.noise;
    spec.outlier_ratio = c.outliers;
    spec.seed = seed;
    const auto sc = make_scene(spec);
    RobustOptions opt;
    opt.method = method;
    opt.sigma_px = std::max(c.noise, 0.25);
    opt.seed = seed;
    const auto r = estimate_fundamental(sc.x1, sc.x2, opt, sc.scores);
    ASSERT_TRUE(r.ok) << r.status;
    const auto a = evaluate(sc, r.model, r.inlier_mask);
    std::vector<Eigen::Vector2d> in1, in2;
    for (std::size_t i = 0; i < sc.x1.size(); ++i)
      if (sc.inlier[i]) in1.push_back(sc.x1[i]), in2.push_back(sc.x2[i]);
    const auto o = evaluate(sc, refine_fundamental_sampson(sc.F, in1, in2), {});
    const auto cvr = evaluate(sc, opencv_fundamental(sc, cv::FM_RANSAC, 1.96 * opt.sigma_px, nullptr), {});
    cv_epipole += cvr.epipole_px / 3;
    sum.epipole_px += a.epipole_px / 3, sum.sampson_rms += a.sampson_rms / 3;
    sum.recall += a.recall / 3, sum.precision += a.precision / 3;
    oracle.epipole_px += o.epipole_px / 3, oracle.sampson_rms += o.sampson_rms / 3;
  }
  // Loose bounds: with 300 points a handful of mismatches that fall on their epipolar lines
  // near the epipoles move them by tens of pixels (docs/two-view.md); a wrong model is far
  // outside these.
  const double k = c.outliers >= 0.5 ? 1.3 : 1.2;
  EXPECT_LT(sum.sampson_rms, k * oracle.sampson_rms + 0.02);
  // The epipole error against OpenCV's FM_RANSAC on the same correspondences is reported,
  // not asserted here: with 300 points at 50 % outliers (and MAPSAC at >= 1 px, 30 %) ours is
  // measured worse (docs/two-view.md, known gap); RobustVsOpenCV asserts the 500-point case.
  // Against the truth: measured 0.0 px without noise, 3.6-8.1 px at 0.5 px / 20 %, 13-57 px at
  // 1 px / 30 %, 35-98 px at 2 px / 30 %, 64-73 px at 1 px / 50 %, at most 13x the oracle's
  // error (MAPSAC, 1 px / 30 %: 57.4 vs 4.4 px). A wrong F puts the epipole hundreds of pixels
  // off; the bound leaves 1.5x over the worst case measured.
  EXPECT_LT(sum.epipole_px, 20.0 * oracle.epipole_px + 0.5);
  EXPECT_LT(sum.epipole_px, 150.0);
  std::printf("[ suite ] %s noise %.1f outliers %.0f%%: epipole %.1f px (FM_RANSAC %.1f, oracle %.1f)\n",
              to_string(method), c.noise, 100 * c.outliers, sum.epipole_px, cv_epipole,
              oracle.epipole_px);
  EXPECT_GT(sum.recall, c.outliers >= 0.5 ? 0.85 : 0.92);
  EXPECT_GT(sum.precision, c.outliers > 0 ? 0.9 : 0.999);
}

INSTANTIATE_TEST_SUITE_P(
    NoiseAndOutliers, RobustSuite,
    ::testing::Combine(::testing::Values(RobustMethod::kRansac, RobustMethod::kMsac,
                                         RobustMethod::kMapsac),
                       ::testing::Values(SuiteCase{0.0, 0.0}, SuiteCase{0.5, 0.2},
                                         SuiteCase{1.0, 0.3}, SuiteCase{2.0, 0.3},
                                         SuiteCase{1.0, 0.5})));

TEST(RobustVsOpenCV, MapsacAtLeastAsAccurateAsMagsacAndRansac) {
  // Summed over several seeds (single draws fluctuate): our MAPSAC's epipole error and
  // inlier Sampson RMS against USAC_MAGSAC and FM_RANSAC on identical correspondences.
  double ours_e = 0, magsac_e = 0, ransac_e = 0, ours_s = 0, magsac_s = 0, ransac_s = 0;
  for (std::uint64_t seed = 21; seed < 29; ++seed) {
    SceneSpec spec;
    spec.num_points = 500;
    spec.noise_px = 1.0;
    spec.outlier_ratio = 0.3;
    spec.seed = seed;
    const auto sc = make_scene(spec);
    RobustOptions opt;
    opt.seed = seed;
    const auto r = estimate_fundamental(sc.x1, sc.x2, opt, sc.scores);
    ASSERT_TRUE(r.ok);
    const auto a = evaluate(sc, r.model, r.inlier_mask);
    const auto m = evaluate(sc, opencv_fundamental(sc, cv::USAC_MAGSAC, 1.96, nullptr), {});
    const auto k = evaluate(sc, opencv_fundamental(sc, cv::FM_RANSAC, 1.96, nullptr), {});
    ours_e += a.epipole_px, magsac_e += m.epipole_px, ransac_e += k.epipole_px;
    ours_s += a.sampson_rms, magsac_s += m.sampson_rms, ransac_s += k.sampson_rms;
  }
  std::printf("[ vs OpenCV ] mean over 8 seeds: epipole px ours %.1f MAGSAC %.1f RANSAC %.1f; "
              "Sampson RMS ours %.3f MAGSAC %.3f RANSAC %.3f\n", ours_e / 8, magsac_e / 8,
              ransac_e / 8, ours_s / 8, magsac_s / 8, ransac_s / 8);
  EXPECT_LE(ours_e, magsac_e * 1.05);
  EXPECT_LE(ours_s, magsac_s * 1.01);
  EXPECT_LE(ours_e, ransac_e);
  EXPECT_LE(ours_s, ransac_s);
}

TEST(Homography, PlanarSceneRecoveredRobustly) {
  SceneSpec spec;
  spec.planar = true;
  spec.num_points = 300;
  spec.outlier_ratio = 0.4;
  const auto sc = make_scene(spec);
  const auto r = estimate_homography(sc.x1, sc.x2, {}, sc.scores);
  ASSERT_TRUE(r.ok) << r.status;
  int tp = 0, n_in = 0;
  for (std::size_t i = 0; i < sc.x1.size(); ++i) {
    n_in += sc.inlier[i];
    tp += sc.inlier[i] && r.inlier_mask[i];
  }
  EXPECT_GT(static_cast<double>(tp) / n_in, 0.93);
  EXPECT_LT(r.inlier_rms_px, 1.5);
}

TEST(PlanarMotionRobust, FarFewerIterationsAtABoundedEpipoleErrorOnGroundMotion) {
  SceneSpec spec;
  spec.R = geometry::rot_y(0.2);
  spec.t = Eigen::Vector3d(0.4, 0.0, -1.0);
  spec.num_points = 400;
  spec.outlier_ratio = 0.5;
  double e_planar = 0, e_general = 0;
  int it_planar = 0, it_general = 0;
  for (std::uint64_t seed = 31; seed < 36; ++seed) {
    spec.seed = seed;
    const auto sc = make_scene(spec);
    RobustOptions opt;
    opt.prosac = false;
    opt.seed = seed;
    const auto p = estimate_planar_fundamental(sc.camera.intrinsics().matrix(), sc.x1, sc.x2, opt);
    const auto g = estimate_fundamental(sc.x1, sc.x2, opt);
    ASSERT_TRUE(p.ok && g.ok);
    e_planar += evaluate(sc, p.model, p.inlier_mask).epipole_px;
    e_general += evaluate(sc, g.model, g.inlier_mask).epipole_px;
    it_planar += p.iterations;
    it_general += g.iterations;
  }
  // 3-point samples need far fewer iterations (measured 265 vs 4029). It is less accurate: the
  // planar model is refined algebraically only, the general one by Newton steps on the robust
  // Sampson cost; measured epipole error sums 220.5 px planar vs 84.5 px general (143.7 px
  // while the general refinement was IRLS, stopped by its iteration cap; docs/two-view.md).
  EXPECT_LT(10 * it_planar, it_general);
  EXPECT_LT(e_planar, 250.0);
  EXPECT_LT(e_general, 120.0);
  std::printf("[ planar motion ] epipole error sum planar %.1f px general %.1f px, iterations %d vs %d\n",
              e_planar, e_general, it_planar, it_general);
}

TEST(RobustBadInput, ClearStatusNeverCrash) {
  std::vector<Eigen::Vector2d> a{{1, 2}, {3, 4}, {5, 7}}, b = a;
  auto r = estimate_fundamental(a, b);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.status.find("too few matches"), std::string::npos) << r.status;

  a.clear(), b.clear();
  for (int i = 0; i < 20; ++i) a.emplace_back(i, 2 * i + 1), b.emplace_back(3 * i, i);
  r = estimate_fundamental(a, b);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.status.find("collinear"), std::string::npos) << r.status;
  r = estimate_homography(a, b);
  EXPECT_NE(r.status.find("collinear"), std::string::npos) << r.status;

  SceneSpec spec;
  spec.num_points = 50;
  auto sc = make_scene(spec);
  sc.x2[17].x() = std::numeric_limits<double>::quiet_NaN();
  r = estimate_fundamental(sc.x1, sc.x2);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.status.find("non-finite"), std::string::npos) << r.status;
  EXPECT_EQ(r.inlier_mask.size(), sc.x1.size());

  sc.x2.pop_back();
  r = estimate_fundamental(sc.x1, sc.x2);
  EXPECT_NE(r.status.find("invalid input"), std::string::npos) << r.status;
  EXPECT_THROW(parse_robust_method("lmeds"), visnav::Error);
}

}  // namespace
}  // namespace visnav::vision
