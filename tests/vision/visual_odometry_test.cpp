// Stereo VO motion estimation on synthetic correspondences (the image-based drift test on a
// rendered 50 m drive is in tests/sim/outdoor_scene_test.cpp).
#include "visnav/vision/visual_odometry.hpp"

#include <gtest/gtest.h>

#include <random>

#include "visnav/core/error.hpp"

namespace visnav::vision {
namespace {

struct Synthetic {
  std::vector<Eigen::Vector3d> points;
  std::vector<cv::Point2f> left, right;
};

Synthetic make(const Eigen::Isometry3d& curr_T_prev, const StereoGeometry& g, int n,
               double noise_px, std::uint64_t seed) {
  std::mt19937 rng(static_cast<unsigned>(seed));
  std::uniform_real_distribution<double> ux(-4, 4), uy(-1, 1.5), uz(2, 15);
  std::normal_distribution<double> nn(0.0, noise_px);
  Synthetic s;
  while (static_cast<int>(s.points.size()) < n) {
    const Eigen::Vector3d p(ux(rng), uy(rng), uz(rng));
    const Eigen::Vector3d q = curr_T_prev * p;
    if (q.z() < 1.0) continue;
    s.points.push_back(p);
    s.left.emplace_back(g.focal_px * q.x() / q.z() + g.cu + nn(rng),
                        g.focal_px * q.y() / q.z() + g.cv + nn(rng));
    s.right.emplace_back(g.focal_px * (q.x() - g.baseline_m) / q.z() + g.cu + nn(rng),
                         s.left.back().y);
  }
  return s;
}

TEST(VisualOdometry, GaussNewtonRecoversMotionAndCovarianceShrinks) {
  const StereoGeometry g{400.0, 0.12, 319.5, 239.5};
  Eigen::Isometry3d truth = Eigen::Isometry3d::Identity();
  truth.linear() = Eigen::AngleAxisd(0.05, Eigen::Vector3d(0.1, 1, 0.05).normalized()).matrix();
  truth.translation() = Eigen::Vector3d(0.03, -0.01, -0.25);
  Matrix6d cov_small, cov_large;
  for (int n : {30, 300}) {
    const Synthetic s = make(truth, g, n, 0.3, 3);
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    Matrix6d info;
    const double rms = refine_stereo_pose(s.points, s.left, s.right, g, 10, T, &info);
    EXPECT_LT(rms, 0.5);
    EXPECT_LT((T.translation() - truth.translation()).norm(), n == 30 ? 0.03 : 0.01);
    EXPECT_LT(Eigen::AngleAxisd(T.rotation().transpose() * truth.rotation()).angle(), 2e-3);
    (n == 30 ? cov_small : cov_large) = 0.09 * info.inverse();
  }
  EXPECT_LT(cov_large.trace(), 0.3 * cov_small.trace());
}

// Arrays of different lengths read left[i] / right[i] past their ends before; now an Error.
TEST(VisualOdometry, RefineRejectsMismatchedArrays) {
  const StereoGeometry g{400.0, 0.12, 319.5, 239.5};
  const Synthetic s = make(Eigen::Isometry3d::Identity(), g, 30, 0.0, 3);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  std::vector<cv::Point2f> short_left(s.left.begin(), s.left.begin() + 3);
  EXPECT_THROW(refine_stereo_pose(s.points, short_left, s.right, g, 5, T), Error);
  EXPECT_THROW(refine_stereo_pose(s.points, s.left, {}, g, 5, T), Error);
  EXPECT_THROW(refine_stereo_pose(s.points, s.left, s.right, g, -1, T), Error);
  // Control: the same arrays, consistent, refine to the (identity) truth with no noise (the
  // residual, measured 7.5e-6 px, is the float rounding of the pixels).
  EXPECT_LT(refine_stereo_pose(s.points, s.left, s.right, g, 5, T), 1e-4);
  EXPECT_LT(T.translation().norm(), 1e-6);
}

TEST(VisualOdometry, FirstFrameAndBadInputs) {
  VisualOdometryOptions o;
  o.geometry = {200.0, 0.12, 159.5, 119.5};
  StereoVisualOdometry vo(o);
  cv::Mat a(240, 320, CV_8U), b(240, 320, CV_8U);
  cv::randu(a, 0, 255);
  cv::randu(b, 0, 255);
  const auto& st = vo.process(a, b);
  EXPECT_FALSE(st.ok);  // nothing to compare with yet
  EXPECT_EQ(vo.frames(), 1);
  EXPECT_THROW(vo.process(a, cv::Mat(100, 100, CV_8U)), Error);
  VisualOdometryOptions bad = o;
  bad.min_disparity = -1.0;
  EXPECT_THROW(StereoVisualOdometry{bad}, Error);
  VisualOdometryOptions bad_prior = o;
  bad_prior.ispkf_prior_sigma_rad = 0.0;
  EXPECT_THROW(StereoVisualOdometry{bad_prior}, Error);
}

}  // namespace
}  // namespace visnav::vision
